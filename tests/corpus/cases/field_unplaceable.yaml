world:
  field: {count: 10000}
