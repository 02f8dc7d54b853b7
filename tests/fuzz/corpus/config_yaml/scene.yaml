floor: carpet
dirt: food
grid:
  origin: [-5, -5]
  size: [200, 200]
  cell: 0.05
