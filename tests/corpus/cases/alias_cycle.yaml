a: &a [1, *a]
food:
  position: *a
