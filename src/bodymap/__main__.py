import sys

try:
    from bodymap.cli import main

    code = main()
except KeyboardInterrupt:  # before the command line's own handler is in place
    print("bodymap: interrupted", file=sys.stderr)
    code = 130
sys.exit(code)
