"""
Facts of the repository's files the docs rely on, checked on the files (not on the docs' prose), and the docs' form:
no commit hashes or tracker words, and the word budget. Quick: it reads text, runs nothing.
"""

import ast
import re
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
ZOO_DOC = ROOT / "docs" / "zoo.md"
# The paper's budgets (Appendix A.2), which the zoo files' entries of its tasks keep
PAPER_BUDGETS = {"GoalFourRooms-v0": 2e5, "GoalLunarLander-v0": 2e5, "GoalLunarLanderContinuous-v0": 2e5, "GoalPusher-v0": 1e6}


def zoo_file(name: str) -> dict:
    """:return: the entries of ``zoo_hyperparams/NAME``"""
    return yaml.safe_load((ROOT / "zoo_hyperparams" / name).read_text())


@pytest.mark.parametrize("name", ["gcsl.yml", "td3.yml", "td3_sb3her.yml", "trpo.yml"])
def test_zoo_files_keep_the_papers_budgets(name):
    entries = zoo_file(name)
    assert {env_id: entries[env_id]["n_timesteps"] for env_id in PAPER_BUDGETS if env_id in entries} == {
        env_id: budget for env_id, budget in PAPER_BUDGETS.items() if env_id in entries
    }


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
    # wgcsl.yml gives GCSL's paper settings (the time-invariant policy) on the paper's tasks
    gcsl, wgcsl = zoo_file("gcsl.yml"), zoo_file("wgcsl.yml")
    for env_id in wgcsl:
        if env_id.startswith(("PointMaze", "FetchPush")):  # gcsl.yml's entry (the library's defaults), half the steps
            expected = {**gcsl[env_id], "train_freq": 2, "gradient_steps": 1, "n_timesteps": wgcsl[env_id]["n_timesteps"]}
            assert wgcsl[env_id] == expected, env_id
        else:
            assert wgcsl[env_id]["policy_kwargs"] == gcsl["GoalFourRooms-v0"]["policy_kwargs"], env_id


def test_images_training_snippet_fits_a_cpu_in_about_a_minute():
    # docs/images.md's training snippet: 100 gradient steps at batch 64 took 39 s on the 2-core machine; the paper's
    # batch 256 is about 4x dearer per step (docs/benchmarks.md's image table), so the budget is counted in batch-64 steps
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


# What a zoo file's comment may not say: results belong in the results CSVs and the docs' generated tables
MEASUREMENT = re.compile(
    r"\+-|±|[Mm]easured|CPU s(?:econds)?\b|success(?: rate)?:? (?:of )?[01]\.\d|\b[01]\.\d+ success"
    r"|has the runs at|solves? it in|saturates|sweep over"
)


@pytest.mark.parametrize("path", sorted((ROOT / "zoo_hyperparams").glob("*.yml")), ids=lambda path: path.name)
def test_zoo_comments_quote_no_measurement(path):
    comments = [line.split("#", 1)[1] for line in path.read_text().splitlines() if "#" in line]
    assert [comment for comment in comments if MEASUREMENT.search(comment)] == []


# The guides (docs/*.md, not the notes) read as documentation: one section per question, short verdicts
MAX_GUIDE_WORDS = 16_000
# README and every page under docs/ are documentation, not a lab notebook: no commit hashes, no tracker talk
COMMIT_HASH = re.compile(r"\b(?=[0-9a-f]*[0-9])(?=[0-9a-f]*[a-f])[0-9a-f]{7,40}\b")
TRACKER_WORDS = re.compile(
    r"the issue asks|issue #|working period|throwaway|before this work|our gcbc|this session|\bstop \d+\b|\bfiled\b",
    re.IGNORECASE,
)
DOCUMENTATION = [ROOT / "README.md", *sorted(path for path in (ROOT / "docs").rglob("*.md") if "_build" not in path.parts)]


def test_guides_fit_the_word_budget():
    words = {path.name: len(path.read_text().split()) for path in sorted((ROOT / "docs").glob("*.md"))}
    assert sum(words.values()) <= MAX_GUIDE_WORDS, f"docs/*.md hold {sum(words.values())} words: {words}"


@pytest.mark.parametrize("path", DOCUMENTATION, ids=lambda path: str(path.relative_to(ROOT)))
def test_documentation_names_no_commit_and_no_tracker(path):
    text = path.read_text()
    assert COMMIT_HASH.findall(text) == [], "name what changed, not a commit"
    # Backticks removed, so that `our gcbc` is caught like our gcbc
    assert [match.group(0) for match in TRACKER_WORDS.finditer(text.replace("`", ""))] == []


def test_commit_hash_and_tracker_patterns():
    assert COMMIT_HASH.findall("commit 14c4af3, arXiv:1912.06088, 1000000 steps, a defaced") == ["14c4af3"]
    assert [m.group(0) for m in TRACKER_WORDS.finditer("stop 3 of the working period; profiled")] == [
        "stop 3",
        "working period",
    ]
