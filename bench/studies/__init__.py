"""Studies: experiments that answer one question once (the learning study of
docs/learning.md, the shared-obstacle approximation); not part of `make
bench`."""
