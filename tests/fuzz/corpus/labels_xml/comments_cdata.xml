<?xml version="1.0"?>
<!DOCTYPE tagset>
<tagset><image><imageName><![CDATA[a <b> & c]]></imageName><taggedRectangles>
<!-- <taggedRectangle center_x="9" /> -->
<taggedRectangle center_x="0.1" center_y="0.2" center_z="0" width_x="0.15" width_y="0.2" width_z="0" height_x="0.1" height_y="0.25" height_z="0" text="&#x41;&lt;&#66;&gt;&quot;" extra="ignored"/>
</taggedRectangles></image></tagset>
