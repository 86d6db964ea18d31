"""Goal-conditioned policies over discretized (or, with ``action_head="gaussian"``, continuous) actions."""

import copy
import inspect
from collections.abc import Sequence
from typing import Any, ClassVar

import numpy as np
import torch as th
from gymnasium import spaces
from stable_baselines3.common.policies import BasePolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor, CombinedExtractor, create_mlp
from stable_baselines3.common.type_aliases import PyTorchObs, Schedule
from torch import nn

from sb3_gcsl.common.action_heads import ACTION_HEADS, CategoricalHead, GaussianHead
from sb3_gcsl.common.discretization import ActionDiscretizer
from sb3_gcsl.common.horizon import EpisodeStepCounter
from sb3_gcsl.common.torch_layers import GoalImageExtractor, image_keys, init_mlp
from sb3_gcsl.common.validation import check_int, check_layer_sizes

HORIZON_ENCODINGS = ("scalar", "thermometer")
DETERMINISTIC_ACTIONS = ("mode", "mean")


class GCSLPolicy(BasePolicy):
    """
    Goal-conditioned policy pi(a | s, g [, h]): features of the observation dict (state and goal), optionally the
    remaining horizon h, then an MLP that outputs logits over a discretized action grid (paper, Appendix A.1), or,
    with ``action_head="gaussian"``, the mean of a Gaussian over continuous actions (OGBench's GCBC actor).

    Acting with a horizon-conditioned policy (``horizon_conditioned=True``) commands h = ``max_horizon`` - steps
    already taken in each env's episode. ``predict`` returns that step count, incremented, as its next ``state``:
    ``evaluate_policy``, rl_zoo3's ``enjoy`` or a loop that feeds back ``state`` and ``episode_start`` count exactly.
    A loop that passes no ``state`` (``model.predict(obs)`` once per env step, the usual SB3 loop) is counted by the
    policy itself: its count for an env restarts when ``episode_start`` says so, when the env's ``desired_goal``
    changes (a goal env samples a new goal at every reset) or after ``max_horizon`` steps. Only a loop that resets
    to the same goal before the time limit, with no ``state`` nor ``episode_start``, would be miscounted.

    :param observation_space: goal-conditioned ``Dict`` observation space
    :param action_space: ``Box`` (finite bounds), ``Discrete`` or ``MultiDiscrete``
    :param lr_schedule: learning rate schedule (only its initial value is used to build the optimizer)
    :param net_arch: hidden layer sizes (authors: [400, 300])
    :param activation_fn: activation function of the hidden layers
    :param action_head: the action distribution (``sb3_gcsl.common.action_heads``): ``"categorical"`` over
        discretized actions (the paper's, the default) or ``"gaussian"``, a Gaussian with a learned state-independent
        standard deviation over ``Box`` actions, greedy action = its mean (imitates continuous actions, e.g. offline
        data of a continuous controller, without rounding them to bins; ``n_bins`` and ``discretization`` then unused)
    :param learn_std: (Gaussian head) learn the log standard deviation; False keeps the standard deviation at 1, a
        maximum-likelihood loss that is half the squared error plus a constant (OGBench's ``const_std=True``)
    :param n_bins: bins per Box action dimension: an int or one int per dimension (authors: 3)
    :param discretization: ``"joint"``, ``"factorized"`` or ``"auto"`` (see ``ActionDiscretizer``)
    :param max_joint_actions: largest number of action combinations that ``"auto"`` models jointly (authors: 100)
    :param deterministic_action: (categorical head, ``Box`` actions) the action of ``deterministic=True``:
        ``"mode"``, the most likely bin (the paper's), or ``"mean"``, the expected action under the categorical, a
        smooth function of the weights. Training is the same either way
    :param horizon_conditioned: feed the remaining horizon h as an input (the paper's time-varying policy). The
        default, None, decides it here, for GCSL and every caller: True exactly when ``max_horizon`` is known, which
        GCSL sets to the env's time limit (the time-varying policy reaches more goals: docs/RESULTS.md).
        False is the paper's default, time-invariant policy pi(a | s, g)
    :param weight_init: init of the MLP: ``"default"`` (PyTorch's) or ``"xavier"`` (OGBench's: Xavier-uniform
        weights, zero biases, the output layer's weights scaled by 0.1; ``sb3_gcsl.common.torch_layers.init_mlp``)
    :param horizon_encoding: how h enters the network: ``"scalar"`` (h / max_horizon) or ``"thermometer"`` (the
        authors' "reverse temperature" encoding, a 0/1 vector of length max_horizon whose entry i is 1[i >= h])
    :param max_horizon: episode length T (GCSL fills it from the env's time limit); required when
        ``horizon_conditioned=True``
    :param max_command_horizon: largest remaining horizon commanded when acting (None: ``max_horizon``). Where the
        training episodes are shorter than the env's time limit (OGBench's stitch datasets: 200-step episodes in
        1,000-step evaluations), the policy learnt no longer horizon, so acting commands at most this many steps
    :param features_extractor_class: features extractor for the observation dict; ``None``: the paper's shared
        convolutional encoder (``GoalImageExtractor``) when the space has image keys (SB3's ``is_image_space``), else
        SB3's ``CombinedExtractor`` (every key flattened)
    :param features_extractor_kwargs: keyword arguments of the features extractor
    :param normalize_images: whether to divide image observations by 255
    :param optimizer_class: optimizer class
    :param optimizer_kwargs: keyword arguments of the optimizer, besides the learning rate (``foreach=True`` unless
        given, or ``fused`` is, where the optimizer accepts it)
    :param value_function: also build a goal-conditioned value V(s, g) with its target network, for WGCSL's weights
        (GCSL sets it from its ``advantage_weights``). V has its own features extractor (the policy's class and
        keyword arguments), then its own MLP; it is not horizon-conditioned, and acting never uses it. The
        ``optimizer`` holds V's parameters in a second parameter group (same settings and learning rate schedule); the
        two share no parameter, so one step on the sum of their losses updates each by its own loss. The target
        network is updated by Polyak averaging only
    :param value_net_arch: hidden layer sizes of V's MLP; None: ``net_arch`` (authors: [400, 300])
    """

    # Whether a horizon-conditioned policy feeds h to ``logits_net`` (HGCSL's feeds it to its high level instead)
    horizon_into_logits: ClassVar[bool] = True

    def __init__(
        self,
        observation_space: spaces.Dict,
        action_space: spaces.Space,
        lr_schedule: Schedule,
        net_arch: list[int] | None = None,
        activation_fn: type[nn.Module] = nn.ReLU,
        action_head: str = "categorical",
        learn_std: bool = True,
        n_bins: int | Sequence[int] = 3,
        discretization: str = "auto",
        max_joint_actions: int = 100,
        deterministic_action: str = "mode",
        horizon_conditioned: bool | None = None,
        max_horizon: int | None = None,
        max_command_horizon: int | None = None,
        horizon_encoding: str = "scalar",
        weight_init: str = "default",
        features_extractor_class: type[BaseFeaturesExtractor] | None = None,
        features_extractor_kwargs: dict[str, Any] | None = None,
        normalize_images: bool = True,
        optimizer_class: type[th.optim.Optimizer] = th.optim.Adam,
        optimizer_kwargs: dict[str, Any] | None = None,
        value_function: bool = False,
        value_net_arch: list[int] | None = None,
    ):
        if features_extractor_class is None:
            has_images = isinstance(observation_space, spaces.Dict) and image_keys(observation_space, not normalize_images)
            features_extractor_class = GoalImageExtractor if has_images else CombinedExtractor
        super().__init__(
            observation_space,
            action_space,
            features_extractor_class,
            features_extractor_kwargs,
            optimizer_class=optimizer_class,
            optimizer_kwargs=optimizer_kwargs,
            normalize_images=normalize_images,
            squash_output=isinstance(action_space, spaces.Box),
        )
        if not normalize_images and issubclass(self.features_extractor_class, GoalImageExtractor):
            self.features_extractor_kwargs.update(normalized_image=True)  # as SB3 does for its CombinedExtractor
        if horizon_conditioned is None:
            horizon_conditioned = max_horizon is not None
        if horizon_conditioned and (not isinstance(max_horizon, (int, np.integer)) or max_horizon < 1):
            raise ValueError(
                f"horizon_conditioned=True needs max_horizon, the episode length, as an int >= 1 (got {max_horizon!r}). "
                "Use an env with a TimeLimit or pass policy_kwargs=dict(max_horizon=...)."
            )
        check_int("max_command_horizon", max_command_horizon, low=1, allow_none=True)
        if action_head not in ACTION_HEADS:
            raise ValueError(f"action_head must be one of {ACTION_HEADS}, got {action_head!r}.")
        if deterministic_action not in DETERMINISTIC_ACTIONS:
            raise ValueError(f"deterministic_action must be one of {DETERMINISTIC_ACTIONS}, got {deterministic_action!r}.")
        if deterministic_action == "mean" and (action_head != "categorical" or not isinstance(action_space, spaces.Box)):
            raise ValueError(
                'deterministic_action="mean" averages the bins of a categorical head over Box actions; this policy has '
                f'a {action_head} head over {type(action_space).__name__} actions. Use the default, "mode".'
            )
        if horizon_encoding not in HORIZON_ENCODINGS:
            raise ValueError(f"horizon_encoding must be one of {HORIZON_ENCODINGS}, got {horizon_encoding!r}.")
        check_layer_sizes("net_arch", net_arch)
        self.net_arch = [400, 300] if net_arch is None else list(net_arch)
        self.activation_fn = activation_fn
        self.action_head = action_head
        self.learn_std = learn_std
        self.n_bins = n_bins
        self.discretization = discretization
        self.max_joint_actions = max_joint_actions
        self.deterministic_action = deterministic_action
        self.horizon_conditioned = horizon_conditioned
        self.max_horizon = max_horizon
        self.max_command_horizon = max_command_horizon
        self.horizon_encoding = horizon_encoding
        self.weight_init = weight_init
        # The categorical head's discretizer (None for the Gaussian head): also maps demonstrations to bins
        self.discretizer: ActionDiscretizer | None = None
        if action_head == "gaussian":
            self.head: CategoricalHead | GaussianHead = GaussianHead(action_space, learn_std=learn_std)
        else:
            self.discretizer = ActionDiscretizer(action_space, n_bins, discretization, max_joint_actions)
            self.head = CategoricalHead(self.discretizer)
        # predict's own per-env step count and last goals, for loops that pass no state (horizon-conditioned only)
        self._step_counter = EpisodeStepCounter()
        self._counted_goals: np.ndarray | None = None

        self.features_extractor = self.make_features_extractor()
        horizon_dim = self.horizon_dim if self.horizon_into_logits else 0
        input_dim = self.features_extractor.features_dim + horizon_dim  # type: ignore[operator]
        self.logits_net = nn.Sequential(*create_mlp(input_dim, self.head.n_outputs, self.net_arch, activation_fn))
        init_mlp(self.logits_net, weight_init)
        optimizer_kwargs = dict(self.optimizer_kwargs)
        if "fused" not in optimizer_kwargs and "foreach" in inspect.signature(self.optimizer_class).parameters:
            # On the CPU PyTorch defaults to a Python loop over the parameters; the multi-tensor implementation gives
            # the same updates in fewer kernel calls (a large share of a step of this small MLP)
            optimizer_kwargs.setdefault("foreach", True)
        self.optimizer = self.optimizer_class(self.parameters(), lr=lr_schedule(1), **optimizer_kwargs)
        check_layer_sizes("value_net_arch", value_net_arch)
        self.value_function = value_function
        self.value_net_arch = list(self.net_arch if value_net_arch is None else value_net_arch)
        if value_function:
            features_extractor = self.make_features_extractor()
            mlp = create_mlp(features_extractor.features_dim, 1, self.value_net_arch, activation_fn)
            self.value_net = nn.ModuleDict({"features_extractor": features_extractor, "mlp": nn.Sequential(*mlp)})
            self.value_net_target = copy.deepcopy(self.value_net).requires_grad_(False)
            self.optimizer.add_param_group({"params": list(self.value_net.parameters())})

    def _get_constructor_parameters(self) -> dict[str, Any]:
        data = super()._get_constructor_parameters()
        data.update(
            net_arch=self.net_arch,
            activation_fn=self.activation_fn,
            action_head=self.action_head,
            learn_std=self.learn_std,
            n_bins=self.n_bins,
            discretization=self.discretization,
            max_joint_actions=self.max_joint_actions,
            deterministic_action=self.deterministic_action,
            horizon_conditioned=self.horizon_conditioned,
            max_horizon=self.max_horizon,
            max_command_horizon=self.max_command_horizon,
            horizon_encoding=self.horizon_encoding,
            weight_init=self.weight_init,
            features_extractor_class=self.features_extractor_class,
            features_extractor_kwargs=self.features_extractor_kwargs,
            normalize_images=self.normalize_images,
            optimizer_class=self.optimizer_class,
            optimizer_kwargs=self.optimizer_kwargs,
            value_function=self.value_function,
            value_net_arch=self.value_net_arch,
        )
        return data

    def value(self, obs: PyTorchObs, target: bool = False) -> th.Tensor:
        """
        :param obs: observation dict; ``desired_goal`` is the goal g
        :param target: evaluate the target network instead
        :return: V(s, g), shape (batch,) (only with ``value_function=True``)
        """
        net = self.value_net_target if target else self.value_net
        return net["mlp"](self.extract_features(obs, net["features_extractor"])).squeeze(dim=1)

    def forward(self, obs: PyTorchObs, horizons: th.Tensor | None = None) -> th.Tensor:
        """
        :param obs: observation dict; ``desired_goal`` is the goal to reach
        :param horizons: remaining horizon of each sample (used only when ``horizon_conditioned``)
        :return: the action head's inputs, shape (batch, head.n_outputs): logits, or the Gaussian's means
        """
        features = self.extract_features(obs, self.features_extractor)
        if self.horizon_into_logits:
            features = self.with_horizons(features, horizons)
        return self.logits_net(features)

    @property
    def horizon_dim(self) -> int:
        """:return: the size of the horizon's input (``encode_horizons``): 0 unless ``horizon_conditioned``"""
        if not self.horizon_conditioned:
            return 0
        return 1 if self.horizon_encoding == "scalar" else self.max_horizon  # type: ignore[return-value]

    def with_horizons(self, features: th.Tensor, horizons: th.Tensor | None) -> th.Tensor:
        """
        :param features: features of a batch of observations
        :param horizons: their remaining horizons (used only when ``horizon_conditioned``)
        :return: the features, then the encoded horizons if the policy is horizon-conditioned
        """
        if not self.horizon_conditioned:
            return features
        if horizons is None:
            raise ValueError("This policy is horizon-conditioned: pass the remaining horizons.")
        return th.cat((features, self.encode_horizons(horizons.to(features.device))), dim=1)

    def encode_horizons(self, horizons: th.Tensor) -> th.Tensor:
        """
        :param horizons: remaining horizons h, shape (batch,)
        :return: the network input for them, shape (batch, 1) or (batch, max_horizon) (see ``horizon_encoding``)
        """
        horizons = horizons.float().reshape(-1, 1)
        if self.horizon_encoding == "scalar":
            return horizons / self.max_horizon
        return (th.arange(self.max_horizon, device=horizons.device) >= horizons).float()  # type: ignore[arg-type]

    def _predict(self, observation: PyTorchObs, deterministic: bool = False) -> th.Tensor:
        if self.horizon_conditioned:
            raise ValueError(
                "A horizon-conditioned policy needs the steps taken in each episode: use predict(obs, state, "
                "episode_start), or act(obs, horizons, deterministic) with the remaining horizons."
            )
        return self.act(observation, None, deterministic)

    def act(
        self,
        obs: PyTorchObs,
        horizons: th.Tensor | None,
        deterministic: bool,
        exploration_alpha: float = 1.0,
        exploration_epsilon: float = 0.0,
    ) -> th.Tensor:
        """
        :param obs: observation dict
        :param horizons: remaining horizons (ignored unless ``horizon_conditioned``)
        :param deterministic: take the most likely action (bin, or the Gaussian's mean) instead of sampling
        :param exploration_alpha: sample from pi_explore proportional to pi^alpha (1: pi itself; ``inf``: most likely action)
        :param exploration_epsilon: probability of a uniformly random action instead
        :return: actions in the policy's action space (scaled to [-1, 1] for Box), shape ``(batch, *action_shape)``
        """
        outputs = self(obs, horizons)
        if deterministic:
            return self.greedy_actions(outputs)
        return self.head.sample(outputs, exploration_alpha, exploration_epsilon)

    def greedy_actions(self, outputs: th.Tensor) -> th.Tensor:
        """
        :param outputs: the network's outputs
        :return: the actions of ``deterministic=True``: the head's most likely action, or (``deterministic_action``
            ``"mean"``) its expected one
        """
        return self.head.mean(outputs) if self.deterministic_action == "mean" else self.head.mode(outputs)

    def _steps_taken(
        self, observation: dict[str, np.ndarray], state: np.ndarray | None, episode_start: np.ndarray | None, batch_size: int
    ) -> np.ndarray:
        """
        Steps already taken in each env's episode: ``state`` when given, else the policy's own count (advanced by
        one for the next call), restarted for envs whose desired goal changed since the last call or that took
        ``max_horizon`` steps; 0 where ``episode_start``.
        """
        if state is not None:
            self._counted_goals = None  # the caller counts: a later loop without state starts afresh
            steps_taken = np.array(state, dtype=np.int64).reshape(-1)
        else:
            goals = np.array(observation["desired_goal"]).reshape(batch_size, -1)
            counter = self._step_counter
            if self._counted_goals is None or len(counter.steps) != batch_size:
                counter.reset(batch_size)
            else:
                counter.restart((goals != self._counted_goals).any(axis=1) | (counter.steps >= (self.max_horizon or 1)))
            self._counted_goals = goals
            steps_taken = counter.steps
        if episode_start is not None:
            steps_taken[np.asarray(episode_start, dtype=bool).reshape(-1)] = 0
        steps_taken = steps_taken.copy()
        if state is None:
            self._step_counter.advance()
        return steps_taken

    def remaining_horizons(self, steps_taken: np.ndarray) -> th.Tensor:
        """
        :param steps_taken: number of steps already taken in each env's episode
        :return: remaining horizon max_horizon - steps_taken, at least 1 and at most ``max_command_horizon``, on the
            CPU (``forward`` moves it to the features' device: the policy's ``device`` property walks every module, a
            cost at every env step)
        """
        horizon = self.max_horizon or 1
        # Once per env step: two ufuncs and from_numpy cost a fifth of np.clip and as_tensor on so few values
        remaining = np.minimum(np.maximum(horizon - np.asarray(steps_taken, dtype=np.int64), 1), self.command_cap)
        return th.from_numpy(remaining.astype(np.float32))

    @property
    def command_cap(self) -> int:
        """:return: the largest remaining horizon that acting commands: ``max_command_horizon``, at most ``max_horizon``"""
        horizon = self.max_horizon or 1
        return horizon if self.max_command_horizon is None else min(horizon, self.max_command_horizon)

    def to_env_actions(self, actions: np.ndarray) -> np.ndarray:
        """
        :param actions: actions in the policy's action space (scaled to [-1, 1] for Box)
        :return: the same actions in the env's action space
        """
        if isinstance(self.action_space, spaces.Box):
            unscaled = self.unscale_action(actions)
            return np.clip(unscaled, self.action_space.low, self.action_space.high).astype(self.action_space.dtype)
        return actions.astype(self.action_space.dtype)

    def predict(  # type: ignore[override]
        self,
        observation: np.ndarray | dict[str, np.ndarray],
        state: np.ndarray | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = False,
    ) -> tuple[np.ndarray, np.ndarray | None]:
        """
        Get the action for an observation dict (a single one or a batch from a VecEnv).

        :param observation: observation dict
        :param state: steps already taken in each env's episode (horizon-conditioned policies only; else passed
            through); ``None``: the policy counts them itself (see the class docstring)
        :param episode_start: marks envs whose episode just started (their step count restarts at 0)
        :param deterministic: the most likely action instead of a sample of pi (``act``'s defaults: ``exploration_alpha``
            1, no epsilon; GCSL's exploration settings apply to its rollouts only)
        :return: actions in the env's action space, and the next ``state``
        """
        self.set_training_mode(False)
        obs_tensor, vectorized_env = self.obs_to_tensor(observation)
        batch_size = next(iter(obs_tensor.values())).shape[0]  # type: ignore[union-attr]
        next_state = state
        horizons = None
        if self.horizon_conditioned:
            steps_taken = self._steps_taken(observation, state, episode_start, batch_size)
            horizons = self.remaining_horizons(steps_taken)
            next_state = steps_taken + 1
        with th.no_grad():
            actions = self.act(obs_tensor, horizons, deterministic).cpu().numpy()
        actions = self.to_env_actions(actions)
        if not vectorized_env:
            actions = actions.squeeze(axis=0)
        return actions, next_state


MultiInputPolicy = GCSLPolicy
