"""
RL Baselines3 Zoo integration, through the installed package (``pip install -e .`` or a wheel): every check runs
``python -m rl_zoo3...`` or ``python -c`` in a fresh interpreter from a temporary folder, as a user would.
"""

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import optuna
import pytest

CONF_DIR = Path(__file__).resolve().parents[1] / "zoo_hyperparams"
ENV_ARGS = ("--env", "GoalFourRooms-v0", "--gym-packages", "sb3_gcsl.envs")
# A few hundred steps, one thread, and training starting early enough to run some gradient steps
SHORT_RUN = ("-n", "300", "--seed", "0", "--num-threads", "1", "--eval-freq", "200", "--eval-episodes", "2")


def _python(args: list[str], cwd: Path) -> str:
    """Run ``python *args`` in ``cwd``; return its stdout, failing the test with its output on a non-zero exit."""
    result = subprocess.run([sys.executable, *args], cwd=cwd, capture_output=True, text=True, timeout=240)
    assert result.returncode == 0, f"{args} failed:\n{result.stdout[-3000:]}\n{result.stderr[-3000:]}"
    return result.stdout


def _monitor_episodes(run_dir: Path) -> list[dict[str, str]]:
    """The episodes of a zoo run's ``0.monitor.csv`` (after its JSON header line)."""
    with open(run_dir / "0.monitor.csv") as monitor_file:
        monitor_file.readline()
        return list(csv.DictReader(monitor_file))


def _train(algo: str, cwd: Path, *extra: str) -> str:
    return _python(["-m", "rl_zoo3.train", "--algo", algo, *ENV_ARGS, "-conf", str(CONF_DIR / f"{algo}.yml"), *extra], cwd)


def test_hook_costs_no_import_without_rl_zoo3(tmp_path):
    code = (
        "import json, sys; print(json.dumps({'finders': [type(f).__name__ for f in sys.meta_path], "
        "'modules': sorted(m for m in sys.modules if m.partition('.')[0] in ('rl_zoo3', 'sb3_gcsl', 'torch'))}))"
    )
    state = json.loads(_python(["-c", code], tmp_path))
    assert "Sb3GcslZooFinder" in state["finders"], "sb3_gcsl_zoo.pth is not installed: pip install -e . (docs/zoo.md)"
    assert state["finders"].count("Sb3GcslZooFinder") == 1  # site may run the .pth line twice
    assert state["modules"] == []


def test_hook_registers_gcsl_when_rl_zoo3_is_imported(tmp_path):
    code = (
        "import rl_zoo3, sb3_gcsl, sb3_gcsl.zoo.sampler as s\n"
        "from rl_zoo3.hyperparams_opt import HYPERPARAMS_CONVERTER, HYPERPARAMS_SAMPLER\n"
        "assert rl_zoo3.ALGOS['gcsl'] is sb3_gcsl.GCSL\n"
        "assert HYPERPARAMS_SAMPLER['gcsl'] is s.sample_gcsl_params\n"
        "assert HYPERPARAMS_CONVERTER['gcsl'] is s.convert_gcsl_params\n"
    )
    _python(["-c", code], tmp_path)


def test_rl_zoo3_internals_the_hook_patches(tmp_path):
    # The hook writes into these rl_zoo3 objects; if a new rl_zoo3 moves one, say which, rather than "invalid choice"
    code = (
        "import inspect\n"
        "import rl_zoo3.enjoy, rl_zoo3.exp_manager, rl_zoo3.hyperparams_opt, rl_zoo3.train, rl_zoo3.utils\n"
        "assert isinstance(rl_zoo3.utils.ALGOS, dict), 'rl_zoo3.utils.ALGOS is no longer a dict'\n"
        "for module in (rl_zoo3.train, rl_zoo3.enjoy, rl_zoo3.exp_manager):\n"
        "    assert module.ALGOS is rl_zoo3.utils.ALGOS, f'{module.__name__} no longer uses rl_zoo3.utils.ALGOS'\n"
        "    if module is not rl_zoo3.exp_manager:\n"
        "        assert 'choices=list(ALGOS' in inspect.getsource(module), f'{module.__name__}: --algo choices moved'\n"
        "for name in ('HYPERPARAMS_SAMPLER', 'HYPERPARAMS_CONVERTER'):\n"
        "    assert getattr(rl_zoo3.exp_manager, name) is getattr(rl_zoo3.hyperparams_opt, name), name + ' moved'\n"
        "manager = rl_zoo3.exp_manager.ExperimentManager\n"
        "assert 'trial_id' in inspect.signature(manager.__init__).parameters, 'ExperimentManager lost trial_id'\n"
    )
    _python(["-c", code], tmp_path)


def test_hook_module_and_pth_agree():
    import site

    import _sb3_gcsl_zoo
    from sb3_gcsl.zoo._hook import REGISTRATIONS

    assert set(REGISTRATIONS) == _sb3_gcsl_zoo.PATCHED_MODULES
    installed = [Path(folder, _sb3_gcsl_zoo.PTH_NAME) for folder in site.getsitepackages()]
    assert [path.read_text() for path in installed if path.is_file()] == [_sb3_gcsl_zoo.PTH_LINE]


def test_manual_registration_without_the_hook(tmp_path):
    # docs/zoo.md's alternative for users who prefer no import hook: two lines before rl_zoo3's train()
    code = (
        "import sys\n"
        "sys.meta_path[:] = [f for f in sys.meta_path if type(f).__name__ != 'Sb3GcslZooFinder']  # no hook\n"
        "from rl_zoo3.train import train\n"
        "from rl_zoo3.utils import ALGOS\n"
        "from sb3_gcsl import GCSL\n"
        "assert 'gcsl' not in ALGOS\n"
        "ALGOS['gcsl'] = GCSL\n"
        "sys.argv = ['train', '--help']\n"
        "train()\n"
    )
    result = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=240)
    assert result.returncode == 0, result.stderr[-3000:]
    assert ",gcsl" in result.stdout or "gcsl," in result.stdout


def test_gcsl_train_logs_success_and_enjoy_loads_it(tmp_path):
    _train("gcsl", tmp_path, *SHORT_RUN, "-params", "learning_starts:100", "random_exploration_steps:150")
    run_dir = tmp_path / "logs" / "gcsl" / "GoalFourRooms-v0_1"
    episodes = _monitor_episodes(run_dir)
    assert len(episodes) == 6 and {episode["is_success"] for episode in episodes} <= {"True", "False"}
    assert np.load(run_dir / "evaluations.npz")["successes"].shape == (1, 2)

    out = _python(
        ["-m", "rl_zoo3.enjoy", "--algo", "gcsl", *ENV_ARGS, "-f", "logs/", "--no-render", "-n", "100", "--num-threads", "1"],
        tmp_path,
    )
    assert "Success rate:" in out and "2 Episodes" in out

    # Continue training with more envs: the default train_freq becomes one episode length of steps
    # (SB3 asserted "You must use only one env when doing episodic training.")
    # (and --tensorboard-log works: the zoo extra installs tensorboard)
    _train("gcsl", tmp_path, "-i", str(run_dir / "GoalFourRooms-v0.zip"), "-n", "200", "--seed", "0",
           "--num-threads", "1", "--eval-freq", "-1", "-params", "n_envs:2", "--tensorboard-log", "tb")  # fmt: skip
    assert (tmp_path / "logs" / "gcsl" / "GoalFourRooms-v0_2" / "GoalFourRooms-v0.zip").is_file()
    assert list((tmp_path / "tb").rglob("events.out.tfevents.*"))


@pytest.mark.parametrize(("algo", "params"), [("td3", ("learning_starts:100",)), ("trpo", ("n_steps:128", "batch_size:64"))])
def test_paper_baselines_train(tmp_path, algo, params):
    _train(algo, tmp_path, *SHORT_RUN, "-params", *params)
    run_dir = tmp_path / "logs" / algo / "GoalFourRooms-v0_1"
    assert "is_success" in _monitor_episodes(run_dir)[0]
    assert (run_dir / "GoalFourRooms-v0.zip").is_file()


def test_optimize_two_workers_share_a_journal_storage(tmp_path):
    storage = tmp_path / "gcsl_study.log"  # rl_zoo3 opens *.log as an Optuna JournalStorage file
    optimize = [
        "-m", "rl_zoo3.train", "--algo", "gcsl", *ENV_ARGS, "-conf", str(CONF_DIR / "gcsl.yml"), "--num-threads", "1",
        "-optimize", "--n-trials", "2", "--n-timesteps", "200", "--eval-episodes", "2", "--sampler", "random",
        "--pruner", "none", "--no-optim-plots", "--storage", str(storage), "--study-name", "gcsl-test",
    ]  # fmt: skip
    workers = [
        subprocess.Popen(
            [sys.executable, *optimize, "--seed", str(seed)],
            cwd=tmp_path,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for seed in (1, 2)
    ]
    for worker in workers:
        stdout, stderr = worker.communicate(timeout=240)
        assert worker.returncode == 0, f"{stdout[-3000:]}\n{stderr[-3000:]}"

    study = optuna.load_study(
        study_name="gcsl-test",
        storage=optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(storage))),
    )
    trials = study.get_trials(states=[optuna.trial.TrialState.COMPLETE])
    assert len(trials) == 4 and {"learning_rate", "n_bins", "gradient_steps_per_env_step"} <= set(trials[0].params)

    # --trial-id rebuilds a trial's hyperparameters with the registered converter
    out = _train("gcsl", tmp_path, "-n", "100", "--num-threads", "1", "--eval-freq", "-1", "--storage", str(storage),
                 "--study-name", "gcsl-test", "--trial-id", "1")  # fmt: skip
    assert f"'n_bins': {trials[1].params['n_bins']}" in out


def test_trial_id_zero_loads_the_first_trial(tmp_path):
    # rl_zoo3 2.9.2 tests the trial id for truth, so "--trial-id 0" loaded nothing; the hook makes it trial 0
    from sb3_gcsl.zoo.sampler import NET_ARCHS

    storage = tmp_path / "study.log"
    study = optuna.create_study(
        study_name="gcsl-trials",
        storage=optuna.storages.JournalStorage(optuna.storages.journal.JournalFileBackend(str(storage))),
    )
    distributions = {
        "learning_rate": optuna.distributions.FloatDistribution(1e-4, 3e-3, log=True),
        "batch_size": optuna.distributions.CategoricalDistribution([64, 128, 256, 512]),
        "net_arch": optuna.distributions.CategoricalDistribution(list(NET_ARCHS)),
        "n_bins": optuna.distributions.IntDistribution(3, 9, step=2),
        "exploration_alpha": optuna.distributions.FloatDistribution(0.25, 4.0, log=True),
        "gradient_steps_per_env_step": optuna.distributions.CategoricalDistribution([0.25, 0.5, 1.0, 2.0]),
        "learning_starts": optuna.distributions.CategoricalDistribution([250, 1000, 5000]),
        "random_exploration_steps": optuna.distributions.CategoricalDistribution([0, 2000, 10_000, 20_000]),
    }
    for n_bins in (5, 7):
        params = dict(learning_rate=1e-3, batch_size=64, net_arch="small", n_bins=n_bins, exploration_alpha=1.0,
                      gradient_steps_per_env_step=1.0, learning_starts=250, random_exploration_steps=0)  # fmt: skip
        study.add_trial(optuna.trial.create_trial(params=params, distributions=distributions, value=0.0))

    common = ("-n", "100", "--num-threads", "1", "--eval-freq", "-1", "--storage", str(storage), "--study-name", "gcsl-trials")
    for trial_id, n_bins in (("0", 5), ("1", 7)):
        out = _train("gcsl", tmp_path, *common, "--trial-id", trial_id)
        assert "Loading from Optuna study..." in out and f"'n_bins': {n_bins}" in out and "'net_arch': [64, 64]" in out


def test_rl_zoo3_console_script_lists_gcsl(tmp_path):
    # The console script's cli imports rl_zoo3.plots, which needs seaborn and scipy: the zoo extra installs them
    script = Path(sys.executable).with_name("rl_zoo3")
    result = subprocess.run([str(script), "train", "--help"], cwd=tmp_path, capture_output=True, text=True, timeout=240)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "gcsl" in result.stdout and "--trial-id" in result.stdout
