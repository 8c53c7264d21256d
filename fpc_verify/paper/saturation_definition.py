"""What Definition 1 implies for every GSF (:data:`DEFINITION`): one claim per item of the paper.

Item 1 is computed: refuted by the counterexample of :mod:`fpc_verify.paper.saturation_bump`
(its D+sigma taken from its own expression). Items 2-7 and (8) are hand proofs, written out in
the evidence; they are ``cited``, not ``proved``: ``cites`` names the standard results they
apply, ``uses`` the clauses of Definition 1 (``def1.*``, the hypotheses of "for every GSF") and
the items they build on. :mod:`fpc_verify.paper.saturation_check` shows them beside each
function's own verdicts, and ``proofs/definition1.md`` is generated from them.
"""

from __future__ import annotations

from fpc_verify.kernel.status import CITED, Claim
from fpc_verify.paper.saturation_bump import bump_item1_claim


class _LazyDefinition(dict):
    """:data:`DEFINITION`: item 1 is computed (from the bump's expression) on first use."""

    def _fill(self) -> None:
        if "item1" not in self:
            super().__setitem__("item1", bump_item1_claim())
            for k in [k for k in self if k != "item1"]:  # keep the items in their order
                super().__setitem__(k, super().pop(k))

    def __getitem__(self, key):
        self._fill()
        return super().__getitem__(key)

    def get(self, key, default=None):
        self._fill()
        return super().get(key, default)

    def items(self):
        self._fill()
        return super().items()

    def __iter__(self):
        self._fill()
        return super().__iter__()


DEFINITION: dict[str, Claim] = _LazyDefinition(
    {
        "item2": Claim(
            "item2",
            CITED,
            "nondecreasing gives D+sigma >= 0; a Lipschitz constant l gives D+sigma <= l; "
            "(a) makes sigma nonconstant so l > 0: take sigma'_M = l",
            cites="the definitions of D+ (upper right Dini derivative) and of a Lipschitz constant",
            uses=("def1.nondecreasing", "def1.lipschitz", "def1.a"),
        ),
        "item3": Claim(
            "item3",
            CITED,
            "for every k > 0: with s = kx, int_0^x sigma(kr)dr = (1/k) int_0^s sigma; for s > 0, "
            "0 <= sigma(u) <= sigma'_M u gives the upper bound, and sigma(u) >= sigma(s) - "
            "sigma'_M (s - u) >= 0 on [s - sigma(s)/sigma'_M, s] gives int_0^s sigma >= "
            "sigma(s)^2/(2 sigma'_M); s < 0 alike. The paper's 'there is a constant k' is weaker "
            "than this 'every k > 0', which Proposition 1 needs",
            cites="comparison of integrals (monotonicity of the integral), substituting u = k r",
            uses=("def1.nondecreasing", "def1.lipschitz", "def1.a", "item2"),
        ),
        "item4": Claim(
            "item4",
            CITED,
            "for every k > 0: sigma(kr) has the sign of r by (a)",
            cites="comparison of integrals (an integrand of the sign of r)",
            uses=("def1.lipschitz", "def1.a"),
        ),
        "item5": Claim(
            "item5",
            CITED,
            "for every k > 0: for x >= 1/k, sigma(kr) >= sigma(1) > 0 on [1/k, x] "
            "(nondecreasing, (a)), so the integral is >= sigma(1)(x - 1/k) -> oo; x < 0 alike",
            cites="comparison of integrals (a lower bound growing linearly)",
            uses=("def1.nondecreasing", "def1.a"),
        ),
        "item6.a": Claim(
            "item6.a",
            CITED,
            "restates strict increase: true for every function",
            cites="the definition of strictly increasing (a restatement)",
            uses=(),
        ),
        "item6.b": Claim(
            "item6.b",
            CITED,
            "sigma_bar is nondecreasing, SI, Lipschitz, (a) by 6a, |sigma_bar| <= |sigma(x+a)| + "
            "|sigma(a)| <= M + |sigma(a)|; the bound is sharp: sup|sigma_bar| = max(sup sigma - "
            "sigma(a), sigma(a) - inf sigma) = M + |sigma(a)| when sigma -> +-M",
            cites="the triangle inequality; sup and inf of a monotone function are its limits",
            uses=("def1.lipschitz", "def1.b", "si", "item6.a"),
        ),
        "item7": Claim(
            "item7",
            CITED,
            "for every v with |v(eta)| < L (continuity of v is not needed): for x > 0, "
            "sigma(v + x) >= sigma(min(v + x, L)) = min(v + x, L) > v = sigma(v); x < 0 alike. "
            "Fails for |v| <= L in general: sigma_h, v = M, x = 1",
            cites="order preservation of a nondecreasing function, with (c)",
            uses=("def1.nondecreasing", "def1.c"),
        ),
        "eq8": Claim(
            "eq8",
            CITED,
            "both inequalities of (8) are, componentwise, |sigma_j(k_j t)| <= kappa |t| (given t "
            "sigma_j(k_j t) >= 0, i.e. (a)); so (8) holds with kappa = max_j k_j sigma'_jM, "
            "and the smallest kappa is max_j k_j sup_{u != 0} sigma_j(u)/u",
            cites="componentwise reduction of (8) (theta = t e_j, and the sum over j)",
            uses=("def1.a", "def1.lipschitz", "item2"),
        ),
    }
)
