"""Nonlinear time integration: Newmark average acceleration, PDIM and the monolithic reference."""
