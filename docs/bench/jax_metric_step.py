"""JAX (CPU, float64) reference of one §5.4.4 training step, the problem of
`crates/tiltlab-contraction/benches/nn.rs` (see its module docs), to compare against
`cargo bench -p tiltlab-contraction --bench nn`.

    pip install jax          # CPU wheel
    python3 docs/bench/jax_metric_step.py [--threads N]

Metric step (`metric_step/3x256/b1024` in the Rust bench): MLP 3→256→256→256→6 (tanh), input
x/10, U = [[sp(o1), o2, o3], [0, sp(o4), o5], [0, 0, sp(o6)]], P = UᵀU + 1e-3 I; per sample the
JVPs of P along φ = f + g sin t and along g; W1..W4 of (5.52) with ρ, λ, ε, p̲ = |raw| + 1e-3
(raw = (30, 0.25, 0.5, 0.01) − 1e-3); μ_i = max over the batch of λ_max(W_i) (eigvalsh);
L = Σ w_i ln(1 + relu(μ_i)), w = (1, 10, 10, 20); one Adam step (lr 1e-3) on the network and on
the constants. Potential step (`potential_step/3x256/b1024`): MLP 3→256→256→256→1, Jacobian by
3 JVPs, MSE against gᵀP of the analytic Lorenz metric, one AdamW step (weight decay 0.01).

The whole step (forward with tangents, eigvalsh, backward, optimiser) is one jitted function;
the timing is the median of repeated calls after compilation (block_until_ready).
"""

import argparse
import os
import sys
import time


def parse():
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=0, help="XLA CPU threads (0: default)")
    ap.add_argument("--repeats", type=int, default=30)
    return ap.parse_args()


args = parse()
if args.threads:
    os.environ["XLA_FLAGS"] = (
        f"--xla_cpu_multi_thread_eigen={'true' if args.threads > 1 else 'false'} "
        f"intra_op_parallelism_threads={args.threads}"
    )
    os.environ["OMP_NUM_THREADS"] = str(args.threads)

import jax  # noqa: E402
import jax.numpy as jnp  # noqa: E402

jax.config.update("jax_enable_x64", True)

SIGMA, RHO_L, BETA = 10.0, 28.0, 8.0 / 3.0
B = 1024
HIDDEN = [256, 256, 256]
W = jnp.array([1.0, 10.0, 10.0, 20.0])


def init_mlp(key, sizes):
    params = []
    for n_in, n_out in zip(sizes[:-1], sizes[1:]):
        key, k1 = jax.random.split(key)
        bound = 1.0 / jnp.sqrt(n_in)
        params.append(
            (
                jax.random.uniform(k1, (n_out, n_in), minval=-bound, maxval=bound),
                jnp.zeros(n_out),
            )
        )
    return params


def mlp(params, x):
    h = x / 10.0
    for w, b in params[:-1]:
        h = jnp.tanh(w @ h + b)
    w, b = params[-1]
    return w @ h + b


def p_of(params, x):
    o = mlp(params, x)
    sp = jax.nn.softplus
    u = jnp.array([[sp(o[0]), o[1], o[2]], [0.0, sp(o[3]), o[4]], [0.0, 0.0, sp(o[5])]])
    return u.T @ u + 1e-3 * jnp.eye(3)


def f(x):
    return jnp.array(
        [SIGMA * (x[1] - x[0]), x[0] * (RHO_L - x[2]) - x[1], x[0] * x[1] - BETA * x[2]]
    )


def g(x):
    return jnp.array([1.0, 2.0 + jnp.sin(x[0]), 0.0])


def per_sample(params, consts, x, t):
    rho, lam, eps, plow = consts
    psi = jnp.sin(t)
    phi = f(x) + g(x) * psi
    df = jax.jacfwd(f)(x)
    dg = jnp.zeros((3, 3)).at[1, 0].set(jnp.cos(x[0]))
    dphi = df + psi * dg
    gx = g(x)
    p, dp_phi = jax.jvp(lambda y: p_of(params, y), (x,), (phi,))
    _, dp_g = jax.jvp(lambda y: p_of(params, y), (x,), (gx,))
    pg = p @ gx
    w1 = dp_phi + dphi.T @ p + p @ dphi - rho * jnp.outer(pg, pg) + 2.0 * lam * p
    lg = dp_g + dg.T @ p + p @ dg
    eye = jnp.eye(3)
    w2 = lg - eps * eye
    w3 = -lg - eps * eye
    w4 = -p + plow * eye
    return jnp.stack([jnp.linalg.eigvalsh(m)[-1] for m in (w1, w2, w3, w4)])


def metric_loss(params, raw, xs, ts):
    consts = jnp.abs(raw) + 1e-3
    mu = jax.vmap(per_sample, in_axes=(None, None, 0, 0))(params, consts, xs, ts).max(axis=0)
    return jnp.sum(W * jnp.log1p(jax.nn.relu(mu)))


def adam_init(tree):
    z = jax.tree_util.tree_map(jnp.zeros_like, tree)
    return (z, z, 0)


def adam_update(tree, grads, state, lr=1e-3, b1=0.9, b2=0.999, eps=1e-8, wd=0.0):
    m, v, k = state
    k = k + 1
    m = jax.tree_util.tree_map(lambda a, gr: b1 * a + (1 - b1) * gr, m, grads)
    v = jax.tree_util.tree_map(lambda a, gr: b2 * a + (1 - b2) * gr * gr, v, grads)
    c1, c2 = 1 - b1**k, 1 - b2**k
    tree = jax.tree_util.tree_map(
        lambda p, a, s: p * (1 - lr * wd) - lr * (a / c1) / (jnp.sqrt(s / c2) + eps), tree, m, v
    )
    return tree, (m, v, k)


@jax.jit
def metric_step(params, raw, sp, sc, xs, ts):
    loss, (gp, gc) = jax.value_and_grad(metric_loss, argnums=(0, 1))(params, raw, xs, ts)
    params, sp = adam_update(params, gp, sp)
    raw, sc = adam_update(raw, gc, sc)
    return loss, params, raw, sp, sc


def lorenz_gtp(x):
    # Analytic metric P = DΦᵀ P̃ DΦ, P̃ = diag(1, 0.02, 0.02), Φ = (x1, x2 − 2x1 + cos x1, x3).
    d = jnp.array([[1.0, 0.0, 0.0], [-2.0 - jnp.sin(x[0]), 1.0, 0.0], [0.0, 0.0, 1.0]])
    p = d.T @ jnp.diag(jnp.array([1.0, 0.02, 0.02])) @ d
    return g(x) @ p


def potential_loss(params, xs, targets):
    def jac(x):
        return jax.jacfwd(lambda y: mlp(params, y)[0])(x)

    return jnp.mean((jax.vmap(jac)(xs) - targets) ** 2)


@jax.jit
def potential_step(params, state, xs, targets):
    loss, gp = jax.value_and_grad(potential_loss)(params, xs, targets)
    params, state = adam_update(params, gp, state, wd=0.01)
    return loss, params, state


def timeit(fn, repeats):
    out = fn()  # compile
    jax.block_until_ready(out)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        jax.block_until_ready(fn())
        times.append(time.perf_counter() - t0)
    times.sort()
    return times[len(times) // 2], times[0]


def main():
    key = jax.random.PRNGKey(0)
    k1, k2, k3, k4 = jax.random.split(key, 4)
    xs = 10.0 * jax.random.normal(k1, (B, 3))
    ts = 2.0 * jnp.pi * jax.random.uniform(k2, (B,))
    params = init_mlp(k3, [3] + HIDDEN + [6])
    raw = jnp.array([30.0, 0.25, 0.5, 0.01]) - 1e-3
    sp, sc = adam_init(params), adam_init(raw)
    state = {"params": params, "raw": raw, "sp": sp, "sc": sc}

    def run_metric():
        loss, p, r, a, b = metric_step(state["params"], state["raw"], state["sp"], state["sc"], xs, ts)
        state.update(params=p, raw=r, sp=a, sc=b)
        return loss

    med, best = timeit(run_metric, args.repeats)
    print(f"jax {jax.__version__}, devices {jax.devices()}, threads {args.threads or 'default'}")
    print(f"metric_step/3x256/b1024: median {med * 1e3:.2f} ms, best {best * 1e3:.2f} ms")

    pparams = init_mlp(k4, [3] + HIDDEN + [1])
    pstate = {"params": pparams, "s": adam_init(pparams)}
    targets = jax.vmap(lorenz_gtp)(xs)

    def run_potential():
        loss, p, s = potential_step(pstate["params"], pstate["s"], xs, targets)
        pstate.update(params=p, s=s)
        return loss

    med, best = timeit(run_potential, args.repeats)
    print(f"potential_step/3x256/b1024: median {med * 1e3:.2f} ms, best {best * 1e3:.2f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
