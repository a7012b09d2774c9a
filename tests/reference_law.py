"""Independent Python implementation of the contact law's closed forms (thesis eqs. 2.1-2.12 and
shared/docs/contact-law.md), written from the equations, not from the C++ code. Tests compare the
YADE law and its C++ pure functions against this."""
import math
from dataclasses import dataclass


@dataclass
class Pair:
    R0: float
    Estar: float
    sigmaY: float
    c2: float = 1.43
    w: float = 0.0
    mu: float = 0.0
    Gstar: float = 0.0

    @property
    def p0(self):
        return 3.0 * self.sigmaY

    @property
    def hy(self):
        # Fe(h) = Fp(h): 4/3 E* sqrt(R0) h^1.5 = 6 pi c2 sigmaY R0 h
        return (6.0 * math.pi * self.c2 * self.sigmaY * self.R0 / (4.0 / 3.0 * self.Estar * math.sqrt(self.R0))) ** 2


def pair_from_materials(R1, R2, E1, nu1, E2, nu2, s1, s2, w1=0.0, w2=0.0, mu1=0.0, mu2=0.0, c2=1.43):
    R0 = R2 if math.isinf(R1) else R1 if math.isinf(R2) else R1 * R2 / (R1 + R2)
    Estar = 1.0 / ((1 - nu1 ** 2) / E1 + (1 - nu2 ** 2) / E2)
    G1, G2 = E1 / (2 * (1 + nu1)), E2 / (2 * (1 + nu2))
    Gstar = 1.0 / ((2 - nu1) / G1 + (2 - nu2) / G2)
    return Pair(R0=R0, Estar=Estar, sigmaY=min(s1, s2), c2=c2, w=math.sqrt(w1 * w2), mu=min(mu1, mu2), Gstar=Gstar)


def hertz(p, h):  # (2.4)
    return 4.0 / 3.0 * p.Estar * math.sqrt(p.R0) * h ** 1.5 if h > 0 else 0.0


def plastic(p, h):  # (2.5)
    return 6.0 * math.pi * p.c2 * p.sigmaY * p.R0 * h if h > 0 else 0.0


def a_hertz(p, h):
    return math.sqrt(p.R0 * h) if h > 0 else 0.0


def a_plastic(p, h):  # (2.6)
    return math.sqrt(2.0 * p.c2 * p.R0 * h) if h > 0 else 0.0


def unloading(p, h0, h):
    """(force without adhesion, a) from (2.9)-(2.11): h0 - h = hu = 2 p0 a0/E* sqrt(1-(a/a0)^2)."""
    a0 = a_plastic(p, h0)
    hu = h0 - h
    hu_max = 2.0 * p.p0 * a0 / p.Estar
    if hu >= hu_max:
        return 0.0, 0.0
    ratio = math.sqrt(1.0 - (hu / hu_max) ** 2)  # a / a0
    F = 2.0 * p.p0 * a0 ** 2 * (math.asin(ratio) - ratio * math.sqrt(1.0 - ratio ** 2))
    return F, a0 * ratio


def residual(p, h0):
    return h0 - 2.0 * p.p0 * a_plastic(p, h0) / p.Estar


def adhesion(p, a):  # last term of (2.11)
    return 2.0 * math.sqrt(2.0 * math.pi * p.w * p.Estar) * a ** 1.5 if (p.w > 0 and a > 0) else 0.0


class Contact:
    """History-carrying reference contact: call step(h) along a path."""

    def __init__(self, pair):
        self.p = pair
        self.h0 = 0.0
        self.yielded = False

    def step(self, h):
        p = self.p
        if not self.yielded:
            if h <= 0:
                return dict(F=0.0, Fcrit=0.0, Fad=0.0, a=0.0, branch=0)
            if hertz(p, h) <= plastic(p, h):
                a = a_hertz(p, h)
                Fad = adhesion(p, a)
                return dict(F=hertz(p, h) - Fad, Fcrit=hertz(p, h), Fad=Fad, a=a, branch=1)
            self.yielded, self.h0 = True, h
        if h >= self.h0:
            self.h0 = h
            a = a_plastic(p, h)
            Fad = adhesion(p, a)
            return dict(F=plastic(p, h) - Fad, Fcrit=plastic(p, h), Fad=Fad, a=a, branch=2)
        F, a = unloading(p, self.h0, h)
        if a == 0:
            return dict(F=0.0, Fcrit=0.0, Fad=0.0, a=0.0, branch=0)
        Fad = adhesion(p, a)
        return dict(F=F - Fad, Fcrit=F, Fad=Fad, a=a, branch=3)


def hertz_contact_duration(m_eff, R0, Estar, v):
    """Duration of a Hertzian impact at relative velocity v (Johnson, Contact Mechanics, 11.2):
    h_max = (15 m v^2 / (16 E* sqrt(R0)))^(2/5), t_c = 2 h_max / v * int_0^1 (1 - x^(5/2))^(-1/2) dx."""
    from scipy.integrate import quad
    h_max = (15.0 * m_eff * v ** 2 / (16.0 * Estar * math.sqrt(R0))) ** 0.4
    # substitute x = 1 - u^2 to remove the end-point singularity
    integral, _ = quad(lambda u: 2.0 * u / math.sqrt(1.0 - (1.0 - u * u) ** 2.5), 0.0, 1.0, limit=200)
    return 2.0 * h_max / v * integral, h_max
