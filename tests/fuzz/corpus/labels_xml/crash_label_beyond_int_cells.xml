<taggedRectangles>
<taggedRectangle center_x="1" center_y="2" center_z="0" width_x="1" width_y="2" width_z="0" height_x="1" height_y="88888885" height_z="0" />
</taggedRectangles>
