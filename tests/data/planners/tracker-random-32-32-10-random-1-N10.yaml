---
# the first 5 agents
map_name: random-32-32-10
scen_type: random
type_id: 1
agents: 5
solution_plan:
  - dl7dl3d2ld
  - l5d10ld2ld15l
  - 2r10dr7dr4d
  - d7rd
  - 2urur2u2r6u
---
# all 10
map_name: random-32-32-10
scen_type: random
type_id: 1
agents: 10
solution_plan:
  - dl7dl3d2ld
  - l5d10ld2ld15l
  - 2r10dr7dr4d
  - d7rd
  - 2urur2u2r6u
  - 2d2l5dld4ld4ld3ldld2ld
  - 4ururu5r4ur7u
  - l2dl2dl5d2ldldl2d4ld2l2d2ldl3dl5dld4l2dldl
  - 4lu
  - d2r3dr2drd2r3d3r
