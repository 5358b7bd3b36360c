"""Calibrations of this project to the atomistic reference's own potentials: parameter sets of the paper's law
and of the multi-shell law fitted to LAMMPS scans with LJ inside AIREBO, graphene shell constants measured with
AIREBO and REBO, and the recommendation of what to use for each potential (``contactlaws.recommend``)."""
