"""The arithmetic of the lifelong-learning baselines, as pure torch functions (hand-checkable, unit-tested).

- A-GEM (Chaudhry et al. 2019; docs/paper-protocol.md, ``utils.grad_proj``): with the current gradient ``g``
  and the reference gradient ``g_ref`` of a batch from the episodic memories, both flattened float32[P],
  ``g <- g - (g.g_ref / g_ref.g_ref) g_ref`` when ``g.g_ref < 0``, else ``g`` unchanged.
- EWC (Kirkpatrick et al. 2017; online: Schwarz et al. 2018; ``pyhanabi/ewc.py``): the Fisher of a task is the
  squared gradient of one training minibatch's IS-weighted mean loss divided by the batch size (not a per-sample
  Fisher, as in the paper's code); the penalty is ``1/2 sum_k sum_i F_k[i] (theta[i] - theta*_k[i])^2``.

Parameters and Fishers are dicts ``name -> tensor`` with the shapes of the network's parameters.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence

import torch


# ------------------------------------------------------------------------------------------ flat gradients
def flat_grad(params: Sequence[torch.nn.Parameter]) -> torch.Tensor:
    """The parameters' ``.grad`` concatenated into one float32[P] vector (zeros where a grad is None)."""
    parts = [p.grad.reshape(-1) if p.grad is not None else torch.zeros(p.numel(), device=p.device) for p in params]
    return torch.cat(parts) if parts else torch.zeros(0)


def set_flat_grad(params: Sequence[torch.nn.Parameter], flat: torch.Tensor) -> None:
    """Write ``flat`` float32[P] back into the parameters' ``.grad`` (inverse of :func:`flat_grad`); a parameter
    without a gradient keeps none when its part of ``flat`` is all zero (so the optimiser still skips it)."""
    i = 0
    for p in params:
        n = p.numel()
        g = flat[i : i + n].view_as(p).to(p.dtype)
        if p.grad is not None:
            p.grad.copy_(g)
        elif bool(g.any()):
            p.grad = g.clone()
        i += n
    if i != flat.numel():
        raise ValueError(f"flat gradient has {flat.numel()} entries, the parameters {i}")


# ------------------------------------------------------------------------------------------ A-GEM
def agem_project(g: torch.Tensor, g_ref: torch.Tensor) -> tuple[torch.Tensor, bool]:
    """(projected gradient float[P], whether it was projected): A-GEM's rule (see the module docstring).

    The projection removes the component of ``g`` along ``g_ref`` only when they conflict (``g.g_ref < 0``),
    so that the reference loss does not increase to first order: afterwards ``g.g_ref == 0``. A zero ``g_ref``
    leaves ``g`` unchanged."""
    dot = torch.dot(g, g_ref)
    ref2 = torch.dot(g_ref, g_ref)
    if bool(dot < 0) and bool(ref2 > 0):
        return g - (dot / ref2) * g_ref, True
    return g, False


# ------------------------------------------------------------------------------------------ EWC
def fisher_from_grads(grads: Mapping[str, torch.Tensor], batch_size: int) -> dict[str, torch.Tensor]:
    """The paper's Fisher estimate from the gradient of one minibatch's mean loss: ``grad**2 / batch_size``."""
    if batch_size < 1:
        raise ValueError("batch_size must be >= 1")
    return {k: g.detach().pow(2) / float(batch_size) for k, g in grads.items()}


def quadratic_penalty(
    params: Mapping[str, torch.Tensor], fisher: Mapping[str, torch.Tensor], star: Mapping[str, torch.Tensor]
) -> torch.Tensor:
    """``1/2 sum_i F[i] (theta[i] - theta*[i])^2`` over every parameter named in ``fisher`` (a 0-d tensor that
    carries the gradient with respect to ``params``)."""
    total = None
    for name, f in fisher.items():
        term = (f * (params[name] - star[name]).pow(2)).sum()
        total = term if total is None else total + term
    if total is None:
        return torch.zeros(())
    return 0.5 * total


def ewc_penalty(
    params: Mapping[str, torch.Tensor],
    terms: Iterable[tuple[Mapping[str, torch.Tensor], Mapping[str, torch.Tensor]]],
    scale: float = 1.0,
) -> torch.Tensor:
    """``scale * sum over (F_k, theta*_k) in terms`` of :func:`quadratic_penalty`.

    Offline EWC passes one term per finished task and ``scale = 1``; online EWC passes its single running term
    with ``scale = gamma`` (times the number of finished tasks in the paper's code, quirk Q5)."""
    total = None
    for fisher, star in terms:
        q = quadratic_penalty(params, fisher, star)
        total = q if total is None else total + q
    if total is None:
        return torch.zeros(())
    return float(scale) * total


def online_fisher(
    new: Mapping[str, torch.Tensor], old: Mapping[str, torch.Tensor] | None, gamma: float
) -> dict[str, torch.Tensor]:
    """Online EWC's running Fisher: ``F <- F_new + gamma * F_old`` (``F_new`` alone for the first task)."""
    if old is None:
        return {k: v.clone() for k, v in new.items()}
    return {k: v + float(gamma) * old[k] for k, v in new.items()}
