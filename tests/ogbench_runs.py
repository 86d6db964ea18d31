"""The seeded offline run of the learning tests on an OGBench maze (docs/ogbench.md's snippet)."""

from pathlib import Path

from sb3_gcsl import GCSL


def medium_maze_success(algorithm: type[GCSL], folder: Path) -> float:
    """
    ``algorithm.from_demonstrations`` with no other argument (seed 0) on 100 episodes of pointmaze-medium-navigate
    (OGBench's procedure, seed 0), 5,000 gradient steps, then OGBench's protocol with 5 episodes per task. About a
    minute of one CPU core.

    :param algorithm: ``GCSL`` or a subclass
    :param folder: where the dataset is written
    :return: the overall success rate
    """
    from sb3_gcsl.envs.ogbench import evaluate_ogbench, generate_dataset, load_ogbench_dataset, make_ogbench_env

    name = "pointmaze-medium-navigate-v0"
    path = generate_dataset(name, folder / f"{name}.npz", num_episodes=100, seed=0)
    env = make_ogbench_env(name)
    model = algorithm.from_demonstrations("MultiInputPolicy", env, load_ogbench_dataset(path, env=env), seed=0)
    model.train_offline(5_000, log_interval=0)
    return evaluate_ogbench(model, name, episodes_per_task=5, seed=1000)["overall"]
