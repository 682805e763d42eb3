# Structural model of the delta-wing plate (delta_wing_sim.structure). SI units (REP-103).
# Keys are the fields of delta_wing_sim.structure.params.StructureParams.
# Sources: "brief" = /shared/brief/physics.md; "paper" = Tang, Henry & Dowell,
# "Nonlinear Aeroelastic Response of Delta Wing to Periodic Gust", J. Aircraft (~2000).
root_chord_m: 0.381            # brief s.1 / paper: root chord c = 15 in
span_m: 0.381                  # brief s.1 / paper: span L = c (45 deg leading-edge sweep)
thickness_m: 0.00238125        # brief s.1 / paper: h = 3/32 in Lucite plate
poisson: 0.45                  # brief s.1 / paper: given
density_kg_m3: 1190.0          # brief s.1: typical PMMA, an assumption of the brief
youngs_modulus_pa: 3.1e+9      # brief s.1: nominal value, replaced by the calibration below
target_first_frequency_hz: 7.47  # brief s.1 / paper: theoretical f_1; E is calibrated to it (null = off)
clamp_start_frac: 0.2          # brief s.1 / paper: root clamped only over x in [0.2c, 0.8c] (9 of 15 in)
clamp_end_frac: 0.8            # brief s.1 / paper
damping_ratio: 0.04            # brief s.1 / paper: measured modal damping, every mode
n_modes: 10                    # brief s.2 / paper: n_xy = 10 transverse modes
mesh_divisions: 20             # our choice (docs/structure.md): root split in 20, nodes at 0.2c and 0.8c
clamp_refinement_levels: 6     # our choice (docs/structure.md): graded mesh at the clamp-end singularities
clamp_refinement_radius_frac: 0.15  # our choice: first refinement radius 0.15 c, halved per level
quadrature_order: 16           # our choice: exact for the degree-16 membrane-energy integrand (quintic w)
inplane_element_order: 2       # brief s.2 (prototype: P2 plane stress); converged, docs/structure.md
m_xy: 10                       # brief s.2 / paper: first 10 in-plane natural modes
inplane_basis: vector          # brief s.2: u, v in the first m_xy in-plane natural modes, each mode a (u, v) field with one
                               # coefficient; reproduces the brief's checked ~0.8. 'split' (independent a_i, b_j) is softer
                               # (0.47): docs/structure.md
measurement_x_frac: 0.95       # brief s.2: measurement point "near the tip", x/c
measurement_y_frac: 0.90       # brief s.2: y/L
