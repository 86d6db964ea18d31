"""
Facts the docs state about files of the repository agree with those files. Quick: it reads text, runs nothing.

docs/zoo.md's "Budgets" paragraph gives each zoo env's ``n_timesteps`` in the hyperparameter files it describes:
``ENV_ID BUDGET``, or ``BUDGET steps for ENV_ID, ENV_ID and ENV_ID`` / ``BUDGET for ENV_ID``, with a file whose entry
differs named in the parenthesis after the env's budget: ``ENV_ID BUDGET (`trpo.yml`: BUDGET; ...)``.
"""

import ast
import re
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
ZOO_DOC = ROOT / "docs" / "zoo.md"
# The files docs/zoo.md's "Hyperparameter files" table describes
ZOO_FILES = ("gcsl.yml", "td3.yml", "td3_sb3her.yml", "trpo.yml")

BUDGET = r"\d+(?:\.\d+)?e\d+"
ENV_ID = r"[A-Za-z][\w]*-v\d+"


def budgets_paragraph() -> str:
    """:return: the paragraph of docs/zoo.md that starts with ``Budgets``, on one line"""
    paragraphs = [" ".join(block.split()) for block in ZOO_DOC.read_text().split("\n\n")]
    matching = [paragraph for paragraph in paragraphs if paragraph.startswith("Budgets")]
    assert len(matching) == 1, "docs/zoo.md should have one paragraph that starts with 'Budgets'"
    return matching[0]


def documented_budgets() -> dict[str, dict[str, float]]:
    """
    :return: for each env id the paragraph names, its budget in each file of ``ZOO_FILES`` (the stated budget, or a
        file's own where the paragraph names that file)
    """
    text = budgets_paragraph()
    budgets: dict[str, dict[str, float]] = {}
    for group in re.finditer(rf"({BUDGET})(?: steps)? for ({ENV_ID}(?:(?:, | and ){ENV_ID})*)", text):
        for env_id in re.findall(ENV_ID, group.group(2)):
            budgets[env_id] = dict.fromkeys(ZOO_FILES, float(group.group(1)))
    for single in re.finditer(rf"({ENV_ID}) ({BUDGET})(?: \(([^)]*)\))?", text):
        env_id, budget, remark = single.groups()
        budgets[env_id] = dict.fromkeys(ZOO_FILES, float(budget))
        for name, own_budget in re.findall(rf"`(\w+\.yml)`: ({BUDGET})", remark or ""):
            budgets[env_id][name] = float(own_budget)
    return budgets


def file_budgets() -> dict[str, dict[str, float]]:
    """:return: for each env id with an entry in one of ``ZOO_FILES``, the ``n_timesteps`` of each file's entry"""
    budgets: dict[str, dict[str, float]] = {}
    for name in ZOO_FILES:
        for env_id, entry in yaml.safe_load((ROOT / "zoo_hyperparams" / name).read_text()).items():
            budgets.setdefault(env_id, {})[name] = float(entry["n_timesteps"])
    return budgets


def test_zoo_doc_fetch_reach_budget_matches_gcsl_yml():
    # The defect this file was written for: the doc said 5e4 for FetchReach-v4, gcsl.yml says 2e4
    assert documented_budgets()["FetchReach-v4"]["gcsl.yml"] == file_budgets()["FetchReach-v4"]["gcsl.yml"] == 2e4


@pytest.mark.parametrize("env_id", sorted(file_budgets()))
def test_zoo_doc_budgets_match_the_hyperparameter_files(env_id):
    documented = documented_budgets()
    assert env_id in documented, f"docs/zoo.md's Budgets paragraph does not give {env_id}'s n_timesteps"
    for name, n_timesteps in file_budgets()[env_id].items():
        assert documented[env_id][name] == n_timesteps, (
            f"docs/zoo.md gives {env_id} {documented[env_id][name]:g} steps for {name}, whose n_timesteps is {n_timesteps:g}"
        )


def test_zoo_doc_says_how_to_enjoy_without_a_display():
    """
    ``rl_zoo3.enjoy`` renders unless given ``--no-render``; on a machine without a display that fails in MuJoCo's GL.
    Checked by hand (rl_zoo3 2.9.2, gymnasium 1.4.0, pygame-ce 2.5.8, MuJoCo 3.3.7): no variable set, a
    ``RuntimeError`` naming ``MUJOCO_GL`` at the first reset; ``MUJOCO_GL=egl`` alone, the episodes run and an
    ``EGLError`` ends the run at close; ``MUJOCO_GL=egl SDL_VIDEODRIVER=dummy``, exit status 0.
    """
    text = ZOO_DOC.read_text()
    enjoy = text.index("python -m rl_zoo3.enjoy")
    section = text[enjoy : text.index("\n## ", enjoy)]
    paragraph = " ".join(section.split())
    for advice in ("without a display", "`--no-render`", "`MUJOCO_GL=egl`", "`SDL_VIDEODRIVER=dummy`"):
        assert advice in paragraph, f"docs/zoo.md does not say {advice!r} where it shows rl_zoo3.enjoy"


def test_wgcsl_yml_has_the_policy_of_gcsl_yml_paper_entries():
    # docs/wgcsl.md: wgcsl.yml gives GCSL's paper settings, the time-invariant policy its quoted runs were measured with
    assert "paper settings (the time-invariant policy" in (ROOT / "docs" / "wgcsl.md").read_text()
    gcsl = yaml.safe_load((ROOT / "zoo_hyperparams" / "gcsl.yml").read_text())
    wgcsl = yaml.safe_load((ROOT / "zoo_hyperparams" / "wgcsl.yml").read_text())
    for env_id in wgcsl:
        if env_id.startswith(("PointMaze", "FetchPush")):  # gcsl.yml's entry (the library's defaults), half the steps
            expected = {**gcsl[env_id], "train_freq": 2, "gradient_steps": 1, "n_timesteps": wgcsl[env_id]["n_timesteps"]}
            assert wgcsl[env_id] == expected, env_id
        else:
            assert wgcsl[env_id]["policy_kwargs"] == gcsl["GoalFourRooms-v0"]["policy_kwargs"], env_id


def test_images_training_snippet_fits_a_cpu_in_about_a_minute():
    # docs/images.md's training snippet: 100 gradient steps at batch 64 took 39 s on the 2-core machine; the paper's
    # batch 256 is about 4x dearer per step (docs/images.md's table), so the budget is counted in batch-64 steps
    text = (ROOT / "docs" / "images.md").read_text()
    snippet = text.split("## Training", 1)[1].split("```python", 1)[1].split("```", 1)[0]
    calls = {node.func.id if isinstance(node.func, ast.Name) else node.func.attr: node for node in ast.walk(ast.parse(snippet))
             if isinstance(node, ast.Call) and isinstance(node.func, (ast.Name, ast.Attribute))}  # fmt: skip
    settings = {keyword.arg: ast.literal_eval(keyword.value) for keyword in calls["GCSL"].keywords}
    budget = ast.literal_eval(calls["learn"].args[0])
    gradient_steps = budget - settings.get("learning_starts", 1_000)
    assert gradient_steps * settings.get("batch_size", 256) / 64 <= 200
    after = text.split("## Training", 1)[1].split("```python", 1)[1].split("```", 1)[1]
    assert after.lstrip().startswith("This snippet took")  # its time on a CPU, right after it


def test_readme_quick_start_gives_the_spread_over_seeds():
    # One seed's result varies with the machine: the Quick start quotes the spread over seeds
    quick_start = (ROOT / "README.md").read_text().split("## Quick start", 1)[1].split("\n## ", 1)[0]
    assert re.search(r"\d\.\d+ ± \d\.\d+", quick_start) and "--seed S" in quick_start


# What a zoo file's comment may not say: results belong in the results CSVs and the docs' generated tables
MEASUREMENT = re.compile(r"\+-|±|[Mm]easured|CPU s(?:econds)?\b|success(?: rate)?:? (?:of )?[01]\.\d|\b[01]\.\d+ success")


@pytest.mark.parametrize("path", sorted((ROOT / "zoo_hyperparams").glob("*.yml")), ids=lambda path: path.name)
def test_zoo_comments_quote_no_measurement(path):
    comments = [line.split("#", 1)[1] for line in path.read_text().splitlines() if "#" in line]
    assert [comment for comment in comments if MEASUREMENT.search(comment)] == []
