"""Model families on small synthetic data with known answers, and sklearn's estimator checks."""

import numpy as np
import pytest
from sklearn.utils.estimator_checks import parametrize_with_checks

from hsl.learn.estimators import (
    PolyClassifier,
    PolyRegressor,
    TableClassifier,
    TableRegressor,
    Timed,
    monomials,
)
from hsl.learn.state import from_state, to_state


@parametrize_with_checks([PolyClassifier(), PolyClassifier(degree=1), PolyRegressor(),
                          PolyRegressor(degree=1, scale=False, bias_column=True),
                          TableClassifier(), TableRegressor(),
                          Timed(PolyClassifier(1), column=0, cap=3),
                          Timed(TableRegressor(), column=0)])
def test_sklearn_conventions(estimator, check):
    check(estimator)


rng = np.random.default_rng(0)
X2 = rng.uniform(-3, 3, size=(60, 2))


def rmse(a, b):
    return float(np.sqrt(np.mean((np.asarray(a) - np.asarray(b)) ** 2)))


def test_linear_recovers_a_linear_map_exactly():
    y = 3 * X2[:, 0] - 2 * X2[:, 1] + 0.5
    m = PolyRegressor(degree=1).fit(X2[:40], y[:40])
    assert rmse(m.predict(X2[40:]), y[40:]) < 1e-10


def test_linear_cannot_fit_a_product_but_quadratic_can():
    y = X2[:, 0] * X2[:, 1]
    assert rmse(PolyRegressor(degree=1).fit(X2[:40], y[:40]).predict(X2[40:]), y[40:]) > 0.5
    q = PolyRegressor(degree=2).fit(X2[:40], y[:40])
    assert rmse(q.predict(X2[40:]), y[40:]) < 1e-9


def test_poly3_recovers_a_cubic():
    y = X2[:, 0] ** 3 - X2[:, 1]
    assert rmse(PolyRegressor(degree=2).fit(X2[:40], y[:40]).predict(X2[40:]), y[40:]) > 0.1
    assert rmse(PolyRegressor(degree=3).fit(X2[:40], y[:40]).predict(X2[40:]), y[40:]) < 1e-8


def test_too_few_rows_for_a_quadratic_prefer_the_linear_answer():
    """With fewer distinct rows than monomials, the data do not determine a quadratic; the
    tapered minimum-norm solve then returns the exact linear map instead of an interpolant."""
    X = rng.uniform(-1, 1, size=(30, 12))  # 12 inputs: 90 monomials, 20 training rows
    y = X[:, 3] - 2 * X[:, 7]
    tapered = PolyRegressor(degree=2).fit(X[:20], y[:20])
    plain = PolyRegressor(degree=2, taper=1.0).fit(X[:20], y[:20])
    assert rmse(tapered.predict(X[20:]), y[20:]) < 0.1 * rmse(plain.predict(X[20:]), y[20:])
    full = rng.uniform(-1, 1, size=(200, 2))  # enough rows: the taper changes nothing
    yq = full[:, 0] * full[:, 1]
    assert np.allclose(PolyRegressor(2).fit(full, yq).coef_,
                       PolyRegressor(2, taper=1.0).fit(full, yq).coef_, atol=1e-8)


def test_a_flat_training_feature_is_ignored_not_amplified():
    X = np.column_stack([rng.uniform(-1, 1, 50), 1e-9 * rng.normal(size=50)])
    y = 2 * X[:, 0] + 1e-3 * rng.normal(size=50)
    m = PolyRegressor(degree=1).fit(X, y)
    off = np.array([[0.5, 1e-3]])  # the flat feature a millimetre off at prediction
    assert abs(m.predict(off)[0] - 1.0) < 0.01


def test_monomials_follow_sklearn_order():
    from sklearn.preprocessing import PolynomialFeatures
    X = rng.normal(size=(5, 3))
    ours = PolyRegressor(degree=3, scale=False)._expand(X)
    theirs = PolynomialFeatures(3, include_bias=False).fit_transform(X)
    assert np.allclose(ours, theirs)
    assert [len(t) for t in monomials(3, 2)] == [3, 6]


def test_scaling_before_expansion_fixes_pixel_sized_inputs():
    """Measured: raw quadratic features of pixel coordinates lose real directions under
    sklearn's default least-squares cut-off; standardising first (hsl) keeps them."""
    px = rng.uniform(0, 1280, size=(80, 2))
    y = 1e-3 * px[:, 0] - 2e-7 * px[:, 0] * px[:, 1] + 4e-6 * px[:, 1] ** 2 - 0.3
    hsl = PolyRegressor(degree=2).fit(px[:60], y[:60])
    authors = PolyRegressor(degree=2, scale=False, cutoff=1e-6, bias_column=True, taper=1.0)
    authors.fit(px[:60], y[:60])
    assert rmse(hsl.predict(px[60:]), y[60:]) < 1e-9
    assert rmse(authors.predict(px[60:]), y[60:]) > 1e-4


def test_classifier_separates_by_a_quadratic_rule():
    y = (X2[:, 0] ** 2 + X2[:, 1] ** 2 > 4).astype(int)
    q = PolyClassifier(degree=2).fit(X2, y)
    assert (q.predict(X2) == y).all()
    lin = PolyClassifier(degree=1).fit(X2, y)
    assert (lin.predict(X2) != y).any()


def test_classifier_with_one_class_is_constant():
    m = PolyClassifier().fit(X2, np.full(len(X2), 7))
    assert (m.predict(rng.normal(size=(5, 2))) == 7).all()


def test_duplicated_rows_equal_weighted_rows():
    X = np.repeat(X2[:10], 3, axis=0)
    y = (X[:, 0] > 0).astype(int)
    a = PolyClassifier().fit(X, y)
    b = PolyClassifier().fit(X2[:10], y[::3], sample_weight=np.full(10, 3.0))
    assert np.allclose(a.coef_, b.coef_) and np.allclose(a.intercept_, b.intercept_)


def test_table_looks_up_seen_rows_and_falls_back_to_the_most_common():
    X = np.array([[0, 0], [0, 1], [1, 0], [0, 1]], float)
    y = np.array([5, 6, 6, 6])
    t = TableClassifier().fit(X, y)
    assert list(t.predict(X)) == [5, 6, 6, 6]
    assert t.predict([[9.0, 9.0]])[0] == 6
    r = TableRegressor().fit(X, np.array([1.0, 2.0, 3.0, 2.0]))
    assert list(r.predict(X)) == [1.0, 2.0, 3.0, 2.0]
    assert r.predict([[9.0, 9.0]])[0] == 2.0  # the most common output row


def test_table_keys_ignore_float_noise_from_upstream_models():
    """A learned caller passes 1e-15 for 0: the look-up must still find the row."""
    X = np.array([[0.0, 1.0], [1.0, 1.0], [2.0, 1.0]])
    t = TableClassifier().fit(X, np.array([3, 4, 5]))
    assert list(t.predict(X + np.array([[-4e-15, 1e-13]]))) == [3, 4, 5]


def test_timed_fits_one_model_per_counter_and_never_crashes_beyond():
    cnt = np.repeat(np.arange(4), 10).astype(float)
    v = rng.uniform(-1, 1, size=40)
    X = np.column_stack([v, cnt])
    y = np.where(cnt == 0, 2 * v, np.where(cnt == 1, -v, 5.0 + 0 * v))
    m = Timed(PolyRegressor(degree=1), column=1).fit(X, y)
    assert rmse(m.predict(X), y) < 1e-9
    # a counter never seen (and far beyond) uses the last model: cnt 2 and 3 both give 5
    assert np.allclose(m.predict(np.array([[0.3, 17.0], [0.3, 1e6]])), 5.0)
    capped = Timed(PolyRegressor(degree=1), column=1, cap=1).fit(X, y)
    assert list(capped.keys_) == [0, 1]  # counters 1, 2, 3 share one model
    assert np.isfinite(capped.predict(np.array([[0.3, 99.0]]))).all()


def test_state_round_trip_predicts_the_same():
    y = (X2[:, 0] > X2[:, 1]).astype(int)
    for est in (PolyClassifier().fit(X2, y), PolyRegressor(3).fit(X2, X2[:, :1] * 2),
                TableClassifier().fit(X2, y), TableRegressor().fit(X2, X2),
                Timed(PolyClassifier(1), 0, 2).fit(np.abs(X2), y)):
        back = from_state(to_state(est))
        assert np.array_equal(back.predict(np.abs(X2)), est.predict(np.abs(X2)))


def test_state_with_inconsistent_arrays_is_refused():
    st = to_state(PolyRegressor(2).fit(X2, X2[:, 0]))
    st["fitted"]["coef_"]["array"][0].pop()
    with pytest.raises(ValueError, match="coefficients"):
        from_state(st)
    st = to_state(PolyRegressor(2).fit(X2, X2[:, 0]))
    st["type"] = "os.system"
    with pytest.raises(ValueError, match="unknown estimator"):
        from_state(st)
