"""Study YAML files: schema, runner and outputs (``aero-opt run STUDY.yaml``)."""
