"""The parts of `make bench` (bench/run.py): one module per part, each with
`part(ctx) -> (results, markdown block)`, TITLE and NEEDS_CPP, and the
measuring scripts a part runs in its own process."""
