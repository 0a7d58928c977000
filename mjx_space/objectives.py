"""The objectives a run may train its network for: the paper's prediction, and the controls that tell how much of h's
spatial structure comes from predicting sensations rather than from the architecture, the motor distribution or the
pictures' own geometry.

Every control keeps the paired run's data, initial weights, optimiser, epochs and h = encode(m) as the metric reads it;
each changes one thing (docs/controls.md):
- `predict`: s_t+1 from (m_t, s_t, m_t+1), the paper's;
- `untrained`: no training, the run's start(key) evaluated (D's chance level for this architecture and motor draw);
- `shuffled`: the targets s_t+1 permuted within each room, once per run (the sensorimotor contingency broken);
- `motor_autoencoder`: h = encode(m) trained to give m back through a decoder (what the motor distribution makes of h);
- `no_context`: s_t+1 from h_t+1 alone, m_t and s_t given as zeros (prediction without the current sensation);
- `sensory_autoencoder`: h = g(s) trained to give s back (is p already in the pictures?); its h is read from the grid's
  poses seen in each of the run's rooms, pooled (the one change this control cannot avoid: h is not a function of m).
"""

from __future__ import annotations

import flax.linen as nn
import jax
import jax.numpy as jnp

from mjx_space.explore import Transitions
from mjx_space.model import MLP
from mjx_space.motors import Body
from mjx_space.plugins import register
from mjx_space.types import Apply, Batch, Objective


def mse(prediction: jax.Array, target: jax.Array) -> jax.Array:
    """The mean squared error, the paper's loss."""
    return jnp.mean((prediction - target) ** 2)


def predict_loss(f: Apply, b: Batch) -> jax.Array:
    """The error of the predicted s_t+1 from (m_t, s_t, m_t+1)."""
    return f.error(f.predict(b.m_t, b.s_t, b.m_tp1), b.s_tp1)


def no_context_loss(f: Apply, b: Batch) -> jax.Array:
    """The error of s_t+1 predicted from m_t+1 alone: m_t and s_t are given as zeros, so h_t is one constant."""
    return f.error(f.predict(jnp.zeros_like(b.m_t), jnp.zeros_like(b.s_t), b.m_tp1), b.s_tp1)


def shuffle_targets(key: jax.Array, data: Transitions, n_rooms: int) -> Transitions:
    """data with s_t+1 permuted within each room (one permutation per room, from key): the target of a transition is
    the sensation that followed another transition of the same room."""
    n = data.s_tp1.shape[0] // n_rooms
    perms = jax.vmap(lambda k: jax.random.permutation(k, n))(jax.random.split(key, n_rooms))
    idx = (perms + n * jnp.arange(n_rooms)[:, None]).reshape(-1)
    return data.replace(s_tp1=data.s_tp1[idx])


def motor_decoder(cfg, body: Body, dim_s: int, precision: str) -> MLP:
    """The motor autoencoder's decoder h -> m: the encoder's hidden widths reversed, then the motors."""
    return MLP((*reversed(tuple(cfg.encoder_hidden)), body.n_motors), cfg.activation, precision, cfg.init)


def reconstruct_loss(f: Apply, b: Batch) -> jax.Array:
    """The mean squared error of m given back from h = encode(m), over the batch's m_t and m_t+1."""
    m = jnp.concatenate([b.m_t, b.m_tp1], 0)
    return mse(f.head(f.encode(m)), m)


class SensoryAutoencoder(nn.Module):
    """g: s -> h through the predictor's hidden widths (768 -> 200 -> 150 -> 100 -> dim_h by default), narrowing as
    the motor encoder does, and h -> s back through them reversed."""

    dim_h: int
    dim_s: int
    hidden: tuple[int, ...]
    activation: str = "selu"
    precision: str = "float32"
    param_init: str = "torch"

    def setup(self):
        self.encoder = MLP((*self.hidden, self.dim_h), self.activation, self.precision, self.param_init)
        self.decoder = MLP((*reversed(self.hidden), self.dim_s), self.activation, self.precision, self.param_init)

    def encode(self, s: jax.Array) -> jax.Array:
        """h = g(s) of sensations scaled to [-1, 1] (N, dim_s)."""
        return self.encoder(s)

    def __call__(self, s: jax.Array) -> jax.Array:
        """s given back from g(s)."""
        return self.decoder(self.encode(s))


def sensory_autoencoder(cfg, body: Body, dim_s: int, precision: str) -> SensoryAutoencoder:
    """The sensory autoencoder of a Config: its dim_h, predictor widths, activation and init."""
    return SensoryAutoencoder(cfg.dim_h, dim_s, tuple(cfg.predictor_hidden), cfg.activation, precision, cfg.init)


def reconstruct_sensation_loss(f: Apply, b: Batch) -> jax.Array:
    """The mean squared error of s given back from h = g(s), over the batch's s_t and s_t+1."""
    s = jnp.concatenate([b.s_t, b.s_tp1], 0)
    return mse(f.head(s), s)


PREDICT = register("objective", "predict")(
    Objective(predict_loss, doc="s_t+1 predicted from (m_t, s_t, m_t+1): the paper's objective")
)
UNTRAINED = register("objective", "untrained")(
    Objective(None, doc="no training: the run's initial weights evaluated (the chance level of D)", trains_on_h=())
)
SHUFFLED = register("objective", "shuffled")(
    Objective(
        predict_loss,
        prepare=shuffle_targets,
        doc="prediction of s_t+1 permuted within each room, once per run (the sensorimotor contingency broken)",
    )
)
MOTOR_AUTOENCODER = register("objective", "motor_autoencoder")(
    Objective(
        reconstruct_loss,
        head=motor_decoder,
        trains_on_h=(),
        doc="h = encode(m) trained to give m back through a decoder (what the motor distribution makes of h)",
    )
)
NO_CONTEXT = register("objective", "no_context")(
    Objective(
        no_context_loss,
        doc="s_t+1 predicted from h_t+1 alone (m_t and s_t given as zeros)",
        trains_on_h=("tp1",),  # h_t is one constant: its weights learn a bias along it alone
    )
)
SENSORY_AUTOENCODER = register("objective", "sensory_autoencoder")(
    Objective(
        reconstruct_sensation_loss,
        head=sensory_autoencoder,
        reads="s",
        doc="h = g(s) trained to give s back, read from the grid's pictures in every room, pooled (is p in them?)",
    )
)
