# Either scenario of the thesis by name: includes apprentice_<scenario>.launch.xml, which
# declares the other arguments (memory_dir, follow_mode, respawn, record, ...); launch
# arguments given here reach it, since an include shares its parent's configurations.
launch:
  - arg:
      name: scenario
      default: 2d
      description: "the thesis' scenario: 2d (a person's arm seen from above) | 3d (a second RTX)"
  - include:
      file: "$(dirname)/apprentice_$(var scenario).launch.xml"
