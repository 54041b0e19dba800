# SPDX-License-Identifier: Apache-2.0
# The 30 t tracked vehicle of Lv et al. 2019 (§5.1-5.3), for tb-vehicle and the bench.
#
# From the paper: mass 30 t, J_e = 2723.6 kg m^2 at slip 0 (eq. 34), rolling resistance
# f = 0.05, and the road moment 4204 Nm (§5.2), which with g = 9.81 implies the sprocket
# radius R = 4204 / (m g f) = 0.2857 m.
# CHOSEN, NOT FROM THE PAPER: every component value below (track part masses and angles,
# wheel masses and radii, drive-wheel inertia, drag, frontal area, contact geometry). The
# paper gives none of them; they are plausible for a 30 t vehicle and were picked so that
# J_e at slip 0 comes out at 2723.6 kg m^2 (tb-vehicle inertia prints the breakdown).
# Masses, counts and inertias are for the whole vehicle (both sides together).
name: tracked-30t
mass_kg: 30000            # whole vehicle, tracks included
sprocket_radius_m: 0.2857 # effective drive-wheel radius R
slip_ratio: 0.0           # delta in v = w R (1 - delta)
left_share: 0.5           # left station carries half of J_e and of the road load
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
