name: tandemx_receding_navigation
description: >
  How good must relative navigation be to keep the TanDEM-X-like helix in its 5 m / 30 m / 5 m
  box in receding horizon? The helix of tandemx_helix_receding (one day, plan three orbits,
  execute one, 1 % / 1 deg manoeuvre errors) with the navigation errors (1-sigma per LVLH axis,
  drawn at every replanning) varied over a grid: position 0.01-1 m, velocity 0.01-1 mm/s; ten
  Monte Carlo runs per case (one when every error is zero). Collected: the mean and 95th
  percentile Δv per day and the rms / max box error per axis over the runs.
base: ../tandemx_helix_receding.yaml
set:
  design.receding.runs: 10
grid:
  design.receding.errors.nav_position_m: [0.01, 0.03, 0.1, 0.3, 1.0]
  design.receding.errors.nav_velocity_mmps: [0.01, 0.03, 0.1, 1.0]
task: solve
metrics:
  dv_per_day_mps: deputies[0].dv_per_day_mps.mean
  dv_per_day_p95_mps: deputies[0].dv_per_day_mps.p95
  radial_rms_km: deputies[0].box_error_km.radial.rms
  along_track_rms_km: deputies[0].box_error_km.along_track.rms
  cross_track_rms_km: deputies[0].box_error_km.cross_track.rms
  along_track_max_km: deputies[0].box_error_km.along_track.max
  outside_box_fraction: deputies[0].box_exceedance_fraction
plots:
  - {x: design.receding.errors.nav_position_m, y: dv_per_day_mps, series: design.receding.errors.nav_velocity_mmps,
     logx: true, logy: true, title: "Receding-horizon keeping of the helix: mean Δv per day against the navigation error"}
  - {x: design.receding.errors.nav_position_m, y: along_track_rms_km, series: design.receding.errors.nav_velocity_mmps,
     logx: true, hline: 0.030, title: "Along-track rms error in truth (box half-size 30 m dashed)"}
  - {x: design.receding.errors.nav_position_m, y: radial_rms_km, series: design.receding.errors.nav_velocity_mmps,
     logx: true, hline: 0.005, title: "Radial rms error in truth (box half-size 5 m dashed)"}
