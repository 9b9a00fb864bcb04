# a safe loader must not run this
food: !!python/object/apply:os.system ["echo pwned > corpus-pwned"]
