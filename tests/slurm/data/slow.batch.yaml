# Twenty-four uncertainty cases of about half a second each: a shard runs for seconds, long enough to be cancelled.
name: slurm_slow
studies:
  - name: reliability
    kind: uncertainty
    problems: [../../../problems/paper_maarco.yaml]
    substrates: [dry_sand, snow]
    parameters:
      drive.blade_height: {range: [5 mm, 25 mm, 12]}
    uncertainty:
      samples: 120000
      seed: 11
      distributions:
        cohesion: {dist: lognormal, cv: 0.3}
        friction_angle: {dist: normal, sd: 2 deg}
