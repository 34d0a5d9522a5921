"""Generic hybrid-equation simulator (HyEQ semantics); knows nothing of cars."""
