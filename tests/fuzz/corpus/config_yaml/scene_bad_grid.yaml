floor: kitchen
# dirt left to the name
grid: {origin: [0.5, 1e300], size: [0, 2147483648], cell: -1}
