"""Common ground of the core: the unit interval (clamping, primes), integer hashes, the on-disk cache, the
generic option rules of every entry point (options.py) and quiet imports of libraries.
May import: the standard library and numpy (libraries.py: third-party packages, on first use); nothing else
of the core."""
