"""Eye-arm coordination models: one neuron per joint, image in, joint command out.

Every public name is exported here (``from fuzzy_core.eye_arm import make_model``); each
concern lives in its own module:

* :mod:`~fuzzy_core.eye_arm.base` -- what every kind shares: the base class
  ``EyeArmModel``, the options (``ClassicOptions``, ``FuzzyOptions``, ``RBFOptions``),
  ``FitSummary``, ``NotFittedError``, the kinds (``MODEL_KINDS``, ``FUZZY_KINDS``), the
  registry behind ``make_model`` and ``cross_validate``; the thesis' claim is told there.
* :mod:`~fuzzy_core.eye_arm.classic` -- ``ClassicModel``, the sum-product-logsig neurons of
  sec. 6.2.
* :mod:`~fuzzy_core.eye_arm.fuzzy` -- the fuzzy models of sec. 6.3 with the COAT band
  (eq. 6.3): ``MaxMinModel`` (one kind per alpha solution and MBMS) and ``MaxTFrankModel``.
* :mod:`~fuzzy_core.eye_arm.rbf` -- ``RBFModel``, the radial-basis-function network beyond
  the thesis (optionally on blurred eyes, ``blur_eyes``, with each joint's blur, width and
  ridge chosen by cross-validation).

Importing this package imports every model module, so that each kind is registered.

Public API (used by the ``eye_arm_neuron`` node)::

    MODEL_KINDS
    make_model(kind, **options) -> EyeArmModel
    cross_validate(kind, X, Y, k=5, **options) -> RMSE per joint
    EyeArmModel.fit(X, Y, progress=None) -> FitSummary (progress: FitProgress per epoch)
    EyeArmModel.partial_fit(x, y)
    EyeArmModel.predict(X)
    EyeArmModel.weights
    EyeArmModel.to_arrays() / EyeArmModel.from_arrays(d)
"""

from .base import (
    FUZZY_KINDS,
    MODEL_KINDS,
    ClassicOptions,
    EyeArmModel,
    FitProgress,
    FitSummary,
    FuzzyOptions,
    NotFittedError,
    RBFOptions,
    cross_validate,
    make_model,
)
from .classic import ClassicModel
from .fuzzy import MaxMinModel, MaxTFrankModel
from .rbf import RBFModel, blur_eyes, gaussian_blur_matrix

__all__ = [
    'FUZZY_KINDS',
    'MODEL_KINDS',
    'ClassicModel',
    'ClassicOptions',
    'EyeArmModel',
    'FitProgress',
    'FitSummary',
    'FuzzyOptions',
    'MaxMinModel',
    'MaxTFrankModel',
    'NotFittedError',
    'RBFModel',
    'RBFOptions',
    'blur_eyes',
    'cross_validate',
    'gaussian_blur_matrix',
    'make_model',
]
