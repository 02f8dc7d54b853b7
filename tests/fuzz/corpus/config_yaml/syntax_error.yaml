floor: [unterminated
