# Written by scripts/design_study.py: the snow_designer optimum (optimize/optimize.json) and the
# reliability-based optimum (optimize_reliability/optimize.json) on scattered snow, the scatter of
# problems/maarco.batch.yaml's reliability study.
name: snow_designer_reliability
studies:
  - name: reliability
    kind: uncertainty
    problems: [../../problems/snow_designer.yaml]
    parameters:
      drive.ballast_diameter: [0.13572442925189282 m]
      drive.blade_height: [0.024637785374055414 m]
      drive.pitch_angle: [6.915117738647137 deg]
    uncertainty:
      samples: 4000
      seed: 2026
      reliability: 0.95
      distributions:
        cohesion: {dist: lognormal, cv: 0.3}
        friction_angle: {dist: normal, sd: 2 deg}
        density: {dist: normal, cv: 0.1}
        mu_drive: {dist: uniform, cv: 0.15}
        mu_substrate: {dist: uniform, cv: 0.2}
  - name: reliable_design
    kind: uncertainty
    problems: [../../problems/snow_designer.yaml]
    parameters:
      drive.ballast_diameter: [0.13503832352775708 m]
      drive.blade_height: [0.024980838236121676 m]
      drive.pitch_angle: [7.0665910243388295 deg]
    uncertainty:
      samples: 4000
      seed: 2026
      reliability: 0.95
      distributions:
        cohesion: {dist: lognormal, cv: 0.3}
        friction_angle: {dist: normal, sd: 2 deg}
        density: {dist: normal, cv: 0.1}
        mu_drive: {dist: uniform, cv: 0.15}
        mu_substrate: {dist: uniform, cv: 0.2}
