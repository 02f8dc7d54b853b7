# Photographic floor textures for synthetic scenes (`dirtflow eval --photo-floors`; one
# scene by hand: `dirtflow synth --set floor_image_path=data/textures/<file> --set
# floor_image_tile_m=<width_m> --floor <material>`). The images come from two Debian packages, fetched
# and unpacked by `scripts/setup.sh textures` into data/textures/ (never committed):
#   sweethome3d  Sweet Home 3D's texture catalogue (JPEG inside its jar); the sizes
#                are the catalogue's own (DefaultTexturesCatalog.properties, cm)
#   gimp-data    GIMP's patterns (.pat, converted to .ppm); they carry no size, so
#                each is given one that makes its grain, planks or tiles look real
#
# Every texture belongs to exactly one set: `tune` textures choose parameters,
# `test` textures report them; no image is in both. Each kind of floor has
# textures in both sets. `material` picks the gloss and shading of the built-in
# floor of that name (office wood, kitchen tile, corridor stone, carpet,
# linoleum); `width_m` is the physical width of the whole image (its height
# follows the aspect ratio), repeated over the floor.
textures:
  # wood: planks, parquet, grain
  - {name: wood-sh3d-wooden-floor,  kind: wood, set: tune, file: sweethome3d/woodenFloor.jpg,    width_m: 0.425, material: office}
  - {name: wood-gimp-wood1,         kind: wood, set: tune, file: gimp/wood1.ppm,                 width_m: 0.30,  material: office}
  - {name: wood-gimp-parque1,       kind: wood, set: tune, file: gimp/parque1.ppm,               width_m: 0.20,  material: office}
  - {name: wood-sh3d-old-wooden,    kind: wood, set: test, file: sweethome3d/oldWoodenFloor.jpg, width_m: 0.269, material: office}
  - {name: wood-gimp-wood2,         kind: wood, set: test, file: gimp/wood2.ppm,                 width_m: 0.30,  material: office}
  - {name: wood-gimp-walnut,        kind: wood, set: test, file: gimp/walnut.ppm,                width_m: 0.40,  material: office}
  # tile: ceramic and marble tiles with grout
  - {name: tile-sh3d-grey,          kind: tile, set: tune, file: sweethome3d/greyTile.jpg,       width_m: 0.315, material: kitchen}
  - {name: tile-sh3d-red,           kind: tile, set: tune, file: sweethome3d/redTiles.jpg,       width_m: 0.40,  material: kitchen}
  - {name: tile-gimp-marble2,       kind: tile, set: tune, file: gimp/marble2.ppm,               width_m: 0.60,  material: kitchen}
  - {name: tile-sh3d-light-blue,    kind: tile, set: test, file: sweethome3d/lightBlueTile.jpg,  width_m: 0.335, material: kitchen}
  - {name: tile-sh3d-black-white,   kind: tile, set: test, file: sweethome3d/blackAndWhiteTiles.jpg, width_m: 0.70, material: kitchen}
  - {name: tile-gimp-marble3,       kind: tile, set: test, file: gimp/marble3.ppm,               width_m: 0.60,  material: kitchen}
  # stone: stone tiles, granite, marble, slate
  - {name: stone-sh3d-stone-tiles,  kind: stone, set: tune, file: sweethome3d/stoneTiles.jpg,    width_m: 0.60,  material: corridor}
  - {name: stone-gimp-granite1,     kind: stone, set: tune, file: gimp/granite1.ppm,             width_m: 0.30,  material: corridor}
  - {name: stone-gimp-pink-marble,  kind: stone, set: tune, file: gimp/pink_marble.ppm,          width_m: 0.40,  material: corridor}
  - {name: stone-sh3d-paving,       kind: stone, set: test, file: sweethome3d/pavingStone.jpg,   width_m: 0.423, material: corridor}
  - {name: stone-gimp-marble1,      kind: stone, set: test, file: gimp/marble1.ppm,              width_m: 0.40,  material: corridor}
  - {name: stone-gimp-slate,        kind: stone, set: test, file: gimp/slate.ppm,                width_m: 0.30,  material: corridor}
  # carpet: woven and flecked textiles, fine grain
  - {name: carpet-sh3d-dark-blue,   kind: carpet, set: tune, file: sweethome3d/darkBlueTile.jpg, width_m: 0.335, material: carpet}
  - {name: carpet-gimp-burlap,      kind: carpet, set: tune, file: gimp/burlap.ppm,              width_m: 0.10,  material: carpet}
  - {name: carpet-gimp-leather,     kind: carpet, set: test, file: gimp/leather.ppm,             width_m: 0.15,  material: carpet}
  - {name: carpet-gimp-corkboard,   kind: carpet, set: test, file: gimp/corkboard.ppm,           width_m: 0.30,  material: carpet}
  # concrete: roughcast, speckled and plain screed, cracked stone
  - {name: concrete-sh3d-roughcast, kind: concrete, set: tune, file: sweethome3d/roughcast.jpg,  width_m: 0.20,  material: linoleum}
  - {name: concrete-sh3d-marble-wall, kind: concrete, set: tune, file: sweethome3d/marbleWall.jpg, width_m: 0.50, material: linoleum}
  - {name: concrete-sh3d-stone3,    kind: concrete, set: test, file: sweethome3d/stone3Wall.jpg, width_m: 0.553, material: linoleum}
  - {name: concrete-gimp-cracked,   kind: concrete, set: test, file: gimp/cracked.ppm,           width_m: 0.40,  material: linoleum}
