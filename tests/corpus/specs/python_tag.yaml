kind: !!python/object/apply:os.system ['true']
