%YAML 1.2
---
&a floor: *a
dirt: !!str 12
grid: ~
...
