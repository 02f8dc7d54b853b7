<tagset>

<taggedRectangle center_x="1" center_y="two" center_z="0" width_x="1.5" width_y="2" width_z="0" height_x="1" height_y="2.5" height_z="0" />
</tagset>
