r"""Certified derivatives of the quality with respect to the contacts (``gradient=True``).

:math:`\partial Q/\partial p_i`, :math:`\partial Q/\partial n_i` and
:math:`\partial Q/\partial \mu_i`, for :math:`Q_1` and :math:`Q_\infty`.

**The envelope theorem.** :math:`Q = \min_{\lVert u\rVert = 1} h_W(u)`. For a polyhedral W with Q > 0
the minimum is reached at the normal :math:`a` of the nearest facet F, at distance Q; Q is the
distance from the origin to F's affine hull, :math:`Q = \min_\lambda \lVert\sum_k \lambda_k v_k\rVert`
over the affine combinations of F's vertices :math:`v_k` (primitive wrenches; for :math:`L_\infty`
sums of one generator, or 0, per contact). At the minimiser the foot point is
:math:`Q a = \sum_k \lambda_k v_k` and, by the envelope theorem (Danskin),

.. math:: \frac{\partial Q}{\partial v_k} = \lambda_k\, a ,
          \qquad dQ = \sum_{ij} \lambda_{ij}\, a^\top dw_{ij},

valid where F is the unique nearest facet and its foot point strictly inside it (every
:math:`\lambda_k > 0`, the representation unique). The wrenches :math:`w_{ij}(p_i, n_i, \mu_i)` then
carry it to the contacts (:mod:`graspopt.core._wrench_derivatives`).

**The metric.** Q is measured in :math:`\lVert w\rVert^2 = \lVert F\rVert^2 + \lambda\lVert\tau\rVert^2`:
the stored wrenches carry :math:`\sqrt\lambda\,\tau`, so :math:`a` is a unit vector of the stored
coordinates and :math:`\sqrt\lambda` appears in every torque term of the chain rule
(:math:`\partial Q/\partial p_i` has units of Q per length). The exact method's scaling
:math:`y = Dw` (:func:`~graspopt.core._tolerances.scaling_metric`) is a change of coordinates for
its geometry only; Q and its derivatives do not depend on it (it sets the tolerances). The torque
weight and the centre are held fixed.

**A miss.** A grasp that is not force closure gets the derivative of its signed quality
:math:`-D`, :math:`D = \min_{x \in S}\lVert x\rVert` over the 0-less set S
(:mod:`graspopt.methods._signed`): the nearest point :math:`x^* = \sum\lambda_k v_k` is unique, so
:math:`\partial(-D)/\partial v_k = -\lambda_k x^*/D`, the same formula with :math:`a = -x^*/D`.
For pyramids :math:`x^*` comes from Wolfe's algorithm on the whole batch
(:mod:`graspopt.programs._wolfe`, certified by the closed-form support function), the distance QP
only where its bracket does not close.

**The batch.** The faces of spatial hard-contact pyramids, including those that hold a whole
pyramid base or two contacts' whole sets, are solved for a whole stack at once on the contacts'
aggregate forces (:mod:`._aggregate_faces`); :func:`~._faces.face_of` takes the rest, one by one.

**Curved sets.** For exact cones and soft fingers each contact's support point along u is a closed
form (:class:`~graspopt.core.SupportOracle`), the face touched is spanned by the support points of
the contacts that are active at the optimal direction, and the same argument holds there; the
optimal direction is first refined by Newton's method on the optimality conditions
(:mod:`._curved`).

**Status.** ``"differentiable"`` needs the face's weights unique and positive, every point left out
strictly below it, and, for force-closure grasps, no other facet as near (:mod:`._uniqueness`, one
more certified run); otherwise ``"nondifferentiable"`` with the gradients of the pieces met
(``subgradients``: each nearest facet, each basic representation of the foot point), or
``"uncertified"``. See :class:`~graspopt.methods.QualityGradient`.
"""

from ._driver import with_gradients

__all__ = ["with_gradients"]
