"""The files a user writes or a command reads back (``dualsteer.runtime.files``):
scenarios, parameter sets, input profiles, bundled data, run folders and the
rules for output folders, text files read with one-line errors, and the
declared schemas of the files (``schema``: :class:`Table`, :func:`validate`)."""
from dualsteer._exports import lazy_exports

_API = {
    "load_scenario": ".scenario", "scenario_from_table": ".scenario", "Scenario": ".scenario",
    "SolverOptions": ".scenario", "Initial": ".scenario", "ScenarioError": ".scenario",
    "load_parameters": ".params", "ParameterSet": ".params", "ParameterError": ".params",
    "POSITIVE": ".param_schema", "NON_NEGATIVE": ".param_schema", "parameter_schema": ".param_schema",
    "Profile": ".piecewise", "PackedInputs": ".piecewise", "ProfileError": ".profiles",
    "parse_profile": ".profiles",
    "data_path": ".data", "bundled": ".data", "resolve": ".data", "resolve_near": ".data",
    "load_run": ".run", "RunData": ".run", "RunError": ".run", "RUN_MARKER": ".run",
    "output_folder": ".run", "check_output_folder": ".run", "OutputFolderError": ".run",
    "check_output_path": ".run", "check_output_file": ".run", "write_output_file": ".run",
    "folder_kind": ".run", "run_marker": ".run", "KINDS": ".run",
    "KeyChecks": ".checks",
    "Table": ".schema", "Fault": ".schema", "Finite": ".schema", "number": ".schema", "integer": ".schema",
    "text": ".schema", "flag": ".schema", "validate": ".schema", "convert_table": ".schema", "check_table": ".schema",
    "schema_keys": ".schema",
    "plain_name": ".schema", "PROFILE": ".profiles", "build_profile": ".profiles", "ScenarioTable": ".scenario",
    "read_text": ".textfile", "read_toml": ".textfile", "read_json": ".textfile", "path_kind": ".textfile",
    "read_csv": ".textfile",
}
__getattr__, __dir__ = lazy_exports(__name__, _API)
__all__ = sorted(_API)
