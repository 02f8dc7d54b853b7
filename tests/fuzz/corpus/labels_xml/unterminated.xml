<tagset>
<taggedRectangle center_x="1
