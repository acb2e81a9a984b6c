"""The MLflow model code of a logged rbs surrogate (MLflow "models from code").

:func:`pipelines.tracking.log_surrogate` logs this file, not a pickle: MLflow copies it into the
model and, on ``mlflow.pyfunc.load_model``, runs it to get the model object, which then reads the
saved surrogate directory (``config.json`` + weights, no pickle) from the model's ``surrogate``
artifact. Loading therefore needs ``rbs`` importable, and it runs this file's code: load models
only from stores you trust (see docs/pipelines.md, "Loading a logged model").
"""

import mlflow

from pipelines.tracking import SurrogatePyfunc

mlflow.models.set_model(SurrogatePyfunc())
