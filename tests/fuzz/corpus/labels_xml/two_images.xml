<?xml version="1.0" encoding="UTF-8"?>
<tagset>
<image>
 <imageName>labeling image</imageName>
<taggedRectangles>
<taggedRectangle center_x="1.234" center_y="-0.5" center_z="0" width_x="1.254" width_y="-0.5" width_z="0" height_x="1.234" height_y="-0.47" height_z="0" text="paper &amp; crumbs" />
</taggedRectangles>
</image>
<image>
<taggedRectangles>
<taggedRectangle   text = 'pencil lead & clip'  height_z="0"
   height_y=" 2.5 " height_x="1" center_x="1" center_y="2" center_z="0" width_x="+1.5" width_y="2" width_z="0e0" />
</taggedRectangles>
</image>
</tagset>
