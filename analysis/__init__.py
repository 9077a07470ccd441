"""The analyses of a fuzzy tracking controller: surface and gain, regions, simulation, sweeps."""
