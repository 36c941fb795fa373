# Thirty-two payload cases over the paper's design range: fast, and every one finishes well.
name: slurm_quick
studies:
  - name: payload_grid
    kind: payload
    problems: [../../../problems/paper_maarco.yaml]
    substrates: [dry_sand, snow]
    parameters:
      drive.ballast_diameter: {range: [24 mm, 144 mm, 4]}
      drive.blade_height: {range: [4.5 mm, 27 mm, 4]}
