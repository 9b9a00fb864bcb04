sim: 5
