<tagset><image><taggedRectangles>
</taggedRectangles></image></tagset>
