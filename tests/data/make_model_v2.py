"""Writes tests/data/model_v2.sbm, a version 2 model file kept for tests (model_file_test.cpp,
ModelFile.VersionTwoFilesStillLoad): a Dirichlet model of 3 classes over 2 features, 5 trials,
with a standardisation, written by the version 2 code (the commit that added this script).
    PYTHONPATH=build/python /usr/bin/python3 tests/data/make_model_v2.py tests/data/model_v2.sbm
The test rebuilds the same contents from the numbers below."""
import sys

import numpy as np
import smoothbeta as sb

x = np.array([[0.5, -1.0], [1.5, 0.25], [-0.75, 2.0], [0.0, 0.0], [2.5, -0.5]])
counts = np.array([[1, 0, 0], [0, 2, 1], [0, 0, 1], [1.5, 0.5, 0], [0, 1, 0]], dtype=float)
model = sb.SmoothedDirichlet(x, counts, np.array([0.8, 1.25]), np.array([0.5, 1.0, 2.0]))
model.feature_names = ["u", "v"]
meta = sb.ModelMetadata(loss=0.375, loss_name="pseudo-likelihood", learned=True,
                        standardization=sb.Standardization(np.array([1.0, -2.0]),
                                                           np.array([0.5, 0.0])))
sb.save_model(sys.argv[1], model, meta)
