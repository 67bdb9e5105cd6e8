# colcon's defaults for a run from the repository root (colcon reads colcon_defaults.yaml
# in the working directory): colcon stops descending at the first folder that is a package,
# so the interface package nested in interfaces/ is named as a base path of its own.
# In a workspace (the repository in src/) pass the same as
#   colcon build --base-paths src src/wheel_rail_adhesion/interfaces
build:
  base-paths: [".", "interfaces"]
test:
  base-paths: [".", "interfaces"]
list:
  base-paths: [".", "interfaces"]
info:
  base-paths: [".", "interfaces"]
graph:
  base-paths: [".", "interfaces"]
