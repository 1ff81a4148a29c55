kind: plan-edits
version: 1
product: chair
notes:
- 'corrections of the chair plan learned by: cobot plan learn --synthetic chair --demos 3 --seed 0 --out learned.yaml'
- 'replay: cobot plan edit learned.yaml --out recipes/chair.yaml replay recipes/chair-edits.yaml'
edits:
- op: dof
  child: /chair/leg1
  rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- op: dof
  child: /chair/leg2
  rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- op: dof
  child: /chair/leg3
  rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
- op: dof
  child: /chair/leg4
  rotation_rpy_rad: [0.0, 0.0, -3.1416, 3.1416, 0.0, 0.0]
