def main(argv=None):
    raise SystemExit("ptr: not built yet")
