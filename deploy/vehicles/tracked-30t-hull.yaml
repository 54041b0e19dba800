# SPDX-License-Identifier: Apache-2.0
# The 30 t tracked vehicle of Lv et al. 2019 as one coupled hull on two tracks (issue 16):
# the same vehicle as tracked-30t.yaml (whose per-side model the paper's tests use), with
# model: hull and the hull's own parameters below. docs/vehicle.md, "The coupled hull".
#
# From the paper: mass 30 t, J_e = 2723.6 kg m^2 at slip 0, f = 0.05, R = 0.2857 m (see
# tracked-30t.yaml). CHOSEN, NOT FROM THE PAPER: everything of tracked-30t.yaml that is
# marked so there, and every value of the hull: section, as stated on each line.
name: tracked-30t-hull
model: hull              # per_side (the paper's, the default) or hull
mass_kg: 30000            # whole vehicle, tracks included
sprocket_radius_m: 0.2857 # effective drive-wheel radius R
slip_ratio: 0.0           # must be 0 for the hull: its slip is a result of the traction
left_share: 0.5           # (per_side only; the hull carries both sides itself)
gravity_m_s2: 9.81

track:                    # both tracks, split as in the paper's Fig. 6
  upper_mass_kg: 1100     # upper run, moves at v + w R
  lower_mass_kg: 1200     # ground run, moves at -delta w R
  front_mass_kg: 250      # idler down to the first road wheel
  rear_mass_kg: 250       # last road wheel up to the sprocket
  front_angle_deg: 30     # alpha, front run to the ground
  rear_angle_deg: 20      # beta, rear run to the ground

road_wheels:              # annuli: J = m (R1^2 + R2^2) / 2, rolling on the track at R1
  count: 12
  mass_kg: 170
  outer_radius_m: 0.33
  inner_radius_m: 0.15
idlers:
  count: 2
  mass_kg: 120
  outer_radius_m: 0.30
  inner_radius_m: 0.10
support_rollers:
  count: 6
  mass_kg: 25
  outer_radius_m: 0.12
  inner_radius_m: 0.05
drive_wheels:             # sprocket with hub, given as an inertia; turns at w
  count: 2
  inertia_kgm2: 8.9

road_load:
  model: physical         # or coastdown with coastdown_a_n, _b_n_per_m_s, _c_n_per_m2_s2
  rolling_resistance_coeff: 0.05
  drag_coefficient: 1.0
  frontal_area_m2: 6.5
  air_density_kg_m3: 1.2258 # gives the km/h constant 21.15 of eq. (4)

contact:                  # track ground contact, for the inclination over grade breaks
  length_m: 4.0           # L
  centroid_height_m: 1.1  # h_c above the contact line
  centroid_offset_m: 0.1  # l_d, centroid ahead of the contact middle

hull:                     # the coupled hull (common/vehicle/include/tb/hull.h)
  traction: shear         # rigid (no slip) or shear (Janosi-Hanamoto with adhesion limit)
  track_gauge_m: 2.55     # B, track centre to centre: chosen, typical of a 30 t class vehicle
  yaw_inertia_kgm2: 131225   # I_z = m (6.5^2 + 3.2^2) / 12: a uniform 6.5 m x 3.2 m hull
  pitch_inertia_kgm2: 117725 # I_y = m (6.5^2 + 2.2^2) / 12: the same hull, 2.2 m high
  pitch_frequency_hz: 1.0    # hull pitch on track and suspension: chosen (ride frequency order)
  pitch_damping_ratio: 0.4   # chosen
  adhesion_coeff: 0.8     # mu: tau_max = mu p (cohesion 0) - dry firm ground; chosen
  shear_modulus_m: 0.025  # K of tau = tau_max (1 - e^(-j/K)): Wong tabulates K of the order
                          # of 1..5 cm for firm soils; chosen
  lateral_coeff_max: 0.5  # mu_max in mu_t = mu_max / (0.925 + 0.15 rho / B): chosen
  rolling_speed_coeff_s_m: 0.0 # f_1 in f = f_0 + f_1 |v|: 0 keeps the paper's constant f
  speed_eps_m_s: 0.01     # smoothing of sgn(v) and of the slip at rest (numerics, not physics)
