import os

import pytest

os.environ.setdefault("NUMBA_NUM_THREADS", "2")

# The long tier (`make test-slow`; `make test-all` runs both): long physics runs, every
# variant of a check whose default variant stays in `make test`, every built-in case, the
# quick validation, Dask and plug-in runs.  `make test` keeps one check per capability and
# answers in about ten minutes from an empty Numba cache (most of a cold run is compiling
# kernel variants, so a variant's second check goes here).  Node-id prefixes, with why.
SLOW = (
    "tests/examples/test_validate_quick.py",            # the whole quick validation (~10 min)
    "tests/examples/test_cases_run.py::test_builtin_case_runs_a_few_steps",  # every case (CI's bare smoke too)
    "tests/examples/test_cases_run.py::test_every_option_runs_and_stays_finite",  # compiles every variant
    "tests/examples/test_cases_run.py::test_first_run_into_an_empty_cache",  # compiles into an empty cache
    "tests/examples/test_cases_run.py::test_cell_list_and_all_pairs_give_the_same_run",  # all_pairs: 56 s cold
    "tests/examples/test_toy_wall.py",                  # compiles a plug-in wall treatment
    "tests/examples/test_python_api.py::test_the_example_script_runs",
    "tests/examples/test_sweep.py::test_a_lost_worker_loses_no_run",  # Dask clusters
    "tests/examples/test_sweep.py::test_interrupted_study_resumes",
    "tests/examples/test_restart.py::test_interrupted_and_resumed_run_equals_the_uninterrupted_one[sigint-mdbc]",
    "tests/physics/test_hydrostatic_3d.py::test_3d_hydrostatic_pressure_with_every_wall_treatment[",  # but coulomb
    "tests/physics/test_hydrostatic_3d.py::test_the_other_3d_shapes_hold_a_hydrostatic_column",
    "tests/physics/test_hydrostatic.py::test_the_corrections_keep_the_hydrostatic_pressure",
    "tests/physics/test_sloshing.py::test_spheric10_impact_sequence_coarse",
    "tests/physics/test_sloshing.py::test_forced_sway_below_resonance_matches_linear_theory",
    "tests/physics/test_three_dimensional_runs.py::test_an_accelerated_3d_tank_feels_its_liquids_inertia",
    "tests/physics/test_dam_break.py::test_lobovsky_sensor2",
    "tests/physics/test_baffles.py::test_vertical_baffle_reduces_kishev_peak_wall_pressure",
    "tests/physics/test_no_leaks.py::test_default_coulomb_constants_hold_without_leaks[dam-break-cruchaga",
    "tests/physics/test_no_leaks.py::test_default_coulomb_constants_hold_without_leaks[dam-break-monaghan-0.01-0.7-2-zero]",
    "tests/physics/test_structure_loads.py::test_a_full_closed_3d_tank",
    "tests/physics/test_structure_loads.py::test_a_coupled_run_resumed_ends_as_a_run_straight_through[tld-sway-3d]",
    "tests/physics/test_structure_loads.py::test_the_liquid_moment_on_a_tilted_tank_is_its_weights[2.0]",
    "tests/physics/test_structure_loads.py::test_the_liquid_moment_on_a_tilted_tank_is_its_weights[10.0]",
    "tests/physics/test_structure_loads.py::test_free_decay_energy",
    "tests/physics/test_transducer.py::test_a_resumed_run_reads_its_filtered_transducer",
    "tests/unit/test_structure.py::test_an_empty_tank_on_its_structure_runs_through_the_engine[3]",
    "tests/unit/test_structure.py::test_structure_alone_follows_its_equations_over_20_periods[pendulum]",
    "tests/unit/test_structure.py::test_structure_alone_follows_its_equations_over_20_periods[base",
    "tests/unit/test_structure.py::test_structure_alone_follows_its_equations_over_20_periods[moving",
    "tests/unit/test_structure_rigid.py::test_an_empty_tank_turning_about_two_axes",
    "tests/unit/test_structure_rigid.py::test_a_cardan_pendulum",
    "tests/regression/test_regression.py::test_builtin_cases_reproduce_their_stored_outputs",  # all 50; a subset stays
)
KEEP = ("tests/physics/test_hydrostatic_3d.py::test_3d_hydrostatic_pressure_with_every_wall_treatment[coulomb]",)


def pytest_collection_modifyitems(config, items):
    for item in items:
        if item.nodeid.startswith(SLOW) and not item.nodeid.startswith(KEEP):
            item.add_marker(pytest.mark.slow)
