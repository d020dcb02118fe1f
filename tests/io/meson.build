# io tests (helper)
