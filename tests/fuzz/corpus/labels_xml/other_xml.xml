<?xml version="1.0"?>
<map><cell/></map>
