"""Exact weights of the Stoermer-Cowell multistep scheme of :mod:`formopt.fastprop` (pure math, no CasADi).

For r'' = g(r) with k back values and step h (fastprop's module docstring has the scheme):

- explicit Stoermer predictor r_{n+1} - 2 r_n + r_{n-1} = h^2 sum_i s_i a_{n-i};
- implicit Cowell corrector r_{n+1} - 2 r_n + r_{n-1} = h^2 sum_i c_i a_{n+1-i};
- velocity at an output node v_n = (r_n - r_{n-1}) / h + h sum_i w_i a_{n-i};
- start values r_{-j} = r_0 - j h v_0 + h^2 sum_i W[j][i] a_{-i}.

Each weight is the exact rational integral of a Lagrange basis polynomial against the kernel of
the rule (:func:`lagrange_weights`: the hat 1 - |s| for the second differences). The weights of the
orders in ORDERS are tabulated as 'num/den' strings (``WEIGHT_TABLE``), regenerated and compared
exactly by tests/test_fastprop.py (:func:`exact_weight_table`); other orders are computed.
"""
from __future__ import annotations

import functools
from collections.abc import Sequence
from fractions import Fraction

ORDERS = (8, 10, 12)


def _poly_mul(a: Sequence[Fraction], b: Sequence[Fraction]) -> list[Fraction]:
    out = [Fraction(0)] * (len(a) + len(b) - 1)
    for i, x in enumerate(a):
        for j, y in enumerate(b):
            out[i + j] += x * y
    return out


def _poly_integral(a: Sequence[Fraction], lo, hi) -> Fraction:
    lo, hi = Fraction(lo), Fraction(hi)
    return sum((c * (hi ** (i + 1) - lo ** (i + 1)) / (i + 1) for i, c in enumerate(a)), Fraction(0))


def lagrange_weights(nodes: Sequence[int], segments) -> list[Fraction]:
    """Exact weights (memoized by ``nodes`` and ``segments``: :func:`_lagrange_weights_exact`)."""
    return list(_lagrange_weights_exact(tuple(int(n) for n in nodes),
                                        tuple((lo, hi, tuple(w)) for lo, hi, w in segments)))


@functools.lru_cache(maxsize=None)
def _lagrange_weights_exact(nodes: tuple, segments: tuple) -> tuple:
    """Exact weights q_i = sum over segments (lo, hi, w) of int_lo^hi w(s) L_i(s) ds.

    L_i is the Lagrange basis polynomial of ``nodes`` (in units of h); w is a polynomial given
    by its ascending coefficients. So sum_i q_i f(nodes_i) integrates w * (the interpolant of f).
    """
    out = []
    for i, si in enumerate(nodes):
        L = [Fraction(1)]
        for j, sj in enumerate(nodes):
            if j != i:
                L = _poly_mul(L, [Fraction(-sj, si - sj), Fraction(1, si - sj)])
        out.append(sum((_poly_integral(_poly_mul(L, [Fraction(c) for c in w]), lo, hi) for lo, hi, w in segments),
                       Fraction(0)))
    return tuple(out)


_HAT = ((-1, 0, (1, 1)), (0, 1, (1, -1)))  # the kernel 1 - |s| on [-1, 1]


def stormer_exact(k: int) -> list[Fraction]:
    """The k explicit Stoermer weights computed from the Lagrange integrals (see :func:`stormer_weights`)."""
    return lagrange_weights([-i for i in range(k)], _HAT)


def cowell_exact(k: int) -> list[Fraction]:
    """The k implicit Cowell weights computed from the Lagrange integrals (see :func:`cowell_weights`)."""
    return lagrange_weights([1 - i for i in range(k)], _HAT)


def velocity_exact(k: int) -> list[Fraction]:
    """The k velocity weights computed from the Lagrange integrals (see :func:`velocity_weights`)."""
    return lagrange_weights([-i for i in range(k)], ((-1, 0, (1, 1)),))


def start_exact(k: int) -> list[list[Fraction]]:
    """The k x k starting weights computed from the Lagrange integrals (see :func:`start_weights`)."""
    return [lagrange_weights([-i for i in range(k)], ((0, -j, (-j, -1)),)) for j in range(k)]


_EXACT = {"stormer": stormer_exact, "cowell": cowell_exact, "velocity": velocity_exact, "start": start_exact}


def exact_weight_table(orders: Sequence[int] = ORDERS) -> dict:
    """The exact weights of every order as 'num/den' strings, computed (what WEIGHT_TABLE holds)."""
    out = {}
    for o in orders:
        k = o - 1
        for kind, n in (("stormer", k), ("cowell", k + 1), ("velocity", k)):
            out[(kind, n)] = tuple(str(x) for x in _EXACT[kind](n))
        out[("start", k)] = tuple(tuple(str(x) for x in row) for row in start_exact(k))
    return out


@functools.lru_cache(maxsize=None)
def _weights(kind: str, n: int):
    t = WEIGHT_TABLE.get((kind, n))
    if t is None:
        return _EXACT[kind](n)
    if kind == "start":
        return [[Fraction(x) for x in row] for row in t]
    return [Fraction(x) for x in t]


def stormer_weights(k: int) -> list[Fraction]:
    """Explicit Stoermer: r_{n+1} - 2 r_n + r_{n-1} = h^2 sum_i s_i a_{n-i}, i = 0..k-1."""
    return list(_weights("stormer", k))


def cowell_weights(k: int) -> list[Fraction]:
    """Implicit Cowell: r_{n+1} - 2 r_n + r_{n-1} = h^2 sum_i c_i a_{n+1-i}, i = 0..k-1."""
    return list(_weights("cowell", k))


def velocity_weights(k: int) -> list[Fraction]:
    """v_n = (r_n - r_{n-1}) / h + h sum_i w_i a_{n-i}, i = 0..k-1."""
    return list(_weights("velocity", k))


def start_weights(k: int) -> list[list[Fraction]]:
    """W[j][i]: r_{-j} = r_0 - j h v_0 + h^2 sum_i W[j][i] a_{-i} (j, i = 0..k-1)."""
    return [list(row) for row in _weights("start", k)]


# Exact multistep weights as rationals 'num/den' for the orders in ORDERS (k = order - 1 back values),
# written out from lagrange_weights by exact_weight_table() (tests/test_fastprop.py regenerates and
# compares them exactly): reading them instead of redoing the Fraction arithmetic in every process
# saves ~0.15 s (measured). Keys (kind, number of weights); start: k rows of k.
WEIGHT_TABLE = {
    ("stormer", 7):
        ("84199/60480", "-15487/10080", "52991/20160", "-38963/15120", "30731/20160", "-5071/10080", "863/12096",),
    ("cowell", 8):
        ("275/4032", "13831/15120", "-2099/20160", "811/3360", "-11477/60480", "29/315", "-517/20160", "19/6048",),
    ("velocity", 7):
        ("28549/120960", "275/576", "-5717/13440", "10621/30240", "-7703/40320", "403/6720", "-199/24192",),
    ("start", 7): (
        ("0", "0", "0", "0", "0", "0", "0",),
        ("28549/120960", "275/576", "-5717/13440", "10621/30240", "-7703/40320", "403/6720", "-199/24192",),
        ("1027/1890", "194/105", "-8/9", "788/945", "-97/210", "46/315", "-19/945",),
        ("759/896", "1485/448", "-2403/4480", "45/32", "-3267/4480", "513/2240", "-141/4480",),
        ("1088/945", "1504/315", "-8/105", "2624/945", "-8/9", "32/105", "-8/189",),
        ("35225/24192", "8375/1344", "3125/8064", "25625/6048", "-625/2688", "275/576", "-1375/24192",),
        ("123/70", "54/7", "27/35", "204/35", "27/70", "54/35", "0",),
    ),
    ("stormer", 9):
        ("5537111/3628800", "-2302297/907200", "5347667/907200", "-7830799/907200", "616621/72576",
         "-5083159/907200", "2161547/907200", "-537217/907200", "33953/518400",),
    ("cowell", 10):
        ("8183/129600", "694999/725760", "-240181/907200", "536063/907200", "-613393/907200", "980713/1814400",
         "-54311/181440", "99431/907200", "-2711/113400", "407/172800",),
    ("velocity", 9):
        ("324901/1451520", "8183/14400", "-653203/907200", "50689/56700", "-196277/241920", "92473/181440",
         "-95167/453600", "7703/151200", "-5741/1036800",),
    ("start", 9): (
        ("0", "0", "0", "0", "0", "0", "0", "0", "0",),
        ("324901/1451520", "8183/14400", "-653203/907200", "50689/56700", "-196277/241920", "92473/181440",
         "-95167/453600", "7703/151200", "-5741/1036800",),
        ("58193/113400", "29384/14175", "-81/50", "30916/14175", "-22703/11340", "5968/4725", "-14773/28350",
         "1796/14175", "-521/37800",),
        ("71661/89600", "1467/400", "-4707/2800", "225/64", "-28143/8960", "11079/5600", "-9141/11200", "2223/11200",
         "-387/17920",),
        ("15406/14175", "24832/4725", "-928/567", "80128/14175", "-188/45", "38144/14175", "-15776/14175", "256/945",
         "-418/14175",),
        ("56975/41472", "248375/36288", "-19375/12096", "143375/18144", "-641875/145152", "225/64", "-12875/9072",
         "3125/9072", "-3625/96768",),
        ("93/56", "1476/175", "-549/350", "1776/175", "-639/140", "36/7", "-81/50", "72/175", "-9/200",),
        ("2019731/1036800", "216433/21600", "-98441/64800", "1601467/129600", "-160867/34560", "55223/8100",
         "-127253/129600", "8183/14400", "-57281/1036800",),
        ("31648/14175", "23552/2025", "-7424/4725", "41984/2835", "-14528/2835", "41984/4725", "-7424/14175",
         "23552/14175", "0",),
    ),
    ("stormer", 11):
        ("263465639/159667200", "-296725183/79833600", "1742930263/159667200", "-424402351/19958400",
         "2337301223/79833600", "-1155556697/39916800", "1637523683/79833600", "-29064973/2851200",
         "539999083/159667200", "-53797223/79833600", "3250433/53222400",),
    ("cowell", 12):
        ("4671/78848", "79709557/79833600", "-73217741/159667200", "45558097/39916800", "-136911529/79833600",
         "76162099/39916800", "-126136369/79833600", "4801613/4989600", "-66940613/159667200", "9883229/79833600",
         "-3547921/159667200", "24377/13305600",),
    ("velocity", 11):
        ("41198923/191600640", "4671/7168", "-342968359/319334400", "14221079/7983360", "-13395017/5913600",
         "170469863/79833600", "-5199599/3548160", "9471361/13305600", "-14825963/63866880", "21860567/479001600",
         "-435569/106444800",),
    ("start", 11): (
        ("0", "0", "0", "0", "0", "0", "0", "0", "0", "0", "0",),
        ("41198923/191600640", "4671/7168", "-342968359/319334400", "14221079/7983360", "-13395017/5913600",
         "170469863/79833600", "-5199599/3548160", "9471361/13305600", "-14825963/63866880", "21860567/479001600",
         "-435569/106444800",),
        ("1837879/3742200", "56921/24948", "-2368/945", "228779/51975", "-3518051/623700", "110857/20790",
         "-228551/62370", "55553/31185", "-8951/15400", "213883/1871100", "-3197/311850",),
        ("3016537/3942400", "7875621/1971200", "-12115251/3942400", "8967/1280", "-3492747/394240", "1650699/197120",
         "-11348511/1971200", "1379727/492800", "-144099/157696", "14173/78848", "-9081/563200",),
        ("486238/467775", "889376/155925", "-110416/31185", "1625728/155925", "-12", "1783744/155925",
         "-136384/17325", "39808/10395", "-194918/155925", "23008/93555", "-688/31185",),
        ("50341975/38320128", "2254625/304128", "-5701375/1419264", "7428625/532224", "-91617875/6386688",
         "202025/13824", "-63825875/6386688", "7757875/1596672", "-6752125/4257792", "5977375/19160064",
         "-357475/12773376",),
        ("4891/3080", "2007/220", "-4941/1100", "6729/385", "-127629/7700", "71523/3850", "-12", "11313/1925",
         "-5913/3080", "2909/7700", "-261/7700",),
        ("254865317/136857600", "9882859/912384", "-9061717/1824768", "119736841/5702400", "-15892219/844800",
         "51662317/2280960", "-6696389/506880", "8967/1280", "-103219333/45619200", "30425129/68428800",
         "-1818929/45619200",),
        ("999392/467775", "1955584/155925", "-282944/51975", "84992/3465", "-657088/31185", "92672/3465",
         "-2236544/155925", "1395712/155925", "-2368/945", "9472/18711", "-2368/51975",),
        ("9505053/3942400", "28086669/1971200", "-4656123/788480", "13802643/492800", "-9155511/394240",
         "30244023/985600", "-30198339/1971200", "1072359/98560", "-7429239/3942400", "4671/7168", "-42039/788480",),
        ("401675/149688", "132875/8316", "-80875/12474", "28375/891", "-24125/924", "445175/12474", "-24125/1386",
         "28375/2079", "-80875/49896", "132875/74844", "0",),
    ),
}


def clear_cache() -> None:
    """Forget the weights converted in this process (benchmarks time the conversion)."""
    _weights.cache_clear()


__all__ = ["clear_cache", "ORDERS", "lagrange_weights", "stormer_weights", "cowell_weights", "velocity_weights", "start_weights",
           "stormer_exact", "cowell_exact", "velocity_exact", "start_exact", "exact_weight_table", "WEIGHT_TABLE"]
