# image and metrics regression tests (see tests/regression/README.md)
