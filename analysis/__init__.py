"""Figures and tables regenerated from pastil's HDF5 files alone; nothing here runs a simulation."""
