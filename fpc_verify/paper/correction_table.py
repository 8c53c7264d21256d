"""The corrections to the paper a certificate may list, and the proof steps behind each (data).

:mod:`fpc_verify.paper.corrections` lists one in a certificate only when this run's proof
steps confirm it; ``recheck`` checks that every listed entry is one of these, with the statuses
its steps must have (it does not re-run the steps: ``fpc-verify check-proofs`` does).
"""

from __future__ import annotations

#: Corrections to the paper a certificate uses: (text, printed steps that must be refuted, steps
#: that must be proved or cited). A certificate lists a correction only when this run's check of
#: those steps gave those statuses (:func:`confirmed_corrections`); the tags are built from them.
CORRECTION_TABLE: tuple[tuple[str, tuple[str, ...], tuple[str, ...]], ...] = (
    (
        "(26): beta_M = k_c34 B_FP + mu_M (beta_F + beta_P), with k_c34 >= ||C_x(q,v)||/||v|| "
        "(what (34) needs) in place of Property 5's k_c (which bounds ||C_x v||, not ||C_x^T v||)",
        ("P1.34",),
        ("P1.34c",),
    ),
    (
        "(27): V centred at the equilibrium (17) (P(x_bar) - P(x_bar*)); the printed V is not "
        "zero there. Positivity: the 2x2 in (||s_F + s_P||, ||xdot||), same eps_1 (19) = (67)",
        ("P1.27e",),
        ("P1.27c", "P1.Vcpd"),
    ),
    (
        "(33): the C_x cross term is +eps xdot^T C_x (s_F + s_P) (printed with a minus; (34) "
        "bounds |.|)",
        ("P1.33",),
        ("P1.33c",),
    ),
    (
        "(39): |J_i^T u_FPD + g_i| < T_i (the printed form adds the vector g_x to a scalar)",
        ("S4.39",),
        ("S4.39c",),
    ),
    (
        "(36) -> single matrix Q(eps) > 0 (eps_M_sdp, (25')): a weaker sufficient condition",
        (),
        ("SM.Q", "SM.small_eps", "SM.vdot"),
    ),
)
