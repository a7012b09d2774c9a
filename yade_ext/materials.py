"""Material presets with the thesis's values (Shoaib 2011, ch. 4 and Paper C).

Each function returns a new, not yet appended ``ElastoPlasticAdhesiveMat``; invalid values raise
``ValueError`` naming the parameter (checked in C++ when the material is constructed).
"""
import math

#: Work of adhesion used throughout the thesis [J/m^2] (section 2).
THESIS_WORK_OF_ADHESION = 0.5
#: Coulomb friction coefficient of the thesis [-] (eq. 2.12).
THESIS_FRICTION = 0.1
#: c^2 for an ideally plastic material (eq. 2.5).
THESIS_C2 = 1.43
#: Tangential models of the law (ElastoPlasticAdhesiveMat.frictionModel): 'spring' (Mindlin spring
#: capped by Coulomb, contact-law.md) and 'sliding' (the thesis's eq. 2.12 as written, no sticking).
FRICTION_MODELS = ("spring", "sliding")

ALUMINIUM = dict(density=2700.0, yieldStress=146e6, young=70e9, poisson=0.30)
STEEL = dict(density=7800.0, yieldStress=400e6, young=210e9, poisson=0.35)
#: Water-atomised iron powder (the powder of industrial HVC: Höganäs ASC100.29-type, sponge-free
#: annealed iron). The solid of the particles is nearly pure iron, so the solid's values are pure
#: iron's: density 7874 kg/m^3 (CRC Handbook of Chemistry and Physics), which makes parts of 7.4-7.7
#: g/cm^3 relative densities 0.94-0.98; E = 211 GPa and nu = 0.29 (pure iron, CRC / ASM Handbook
#: vol. 2). The yield stress is the uncertain one: 150 MPa is the 0.2 % proof stress of annealed
#: commercially pure iron (ASM Handbook vol. 1 gives 130-170 MPa; an annealed powder particle is of
#: that kind, its cold work removed by the powder makers' hydrogen anneal), not a measurement on the
#: powder (nanoindentation of the particles would give it). Adhesion and friction are the thesis's
#: values (no measured work of adhesion for oxidised iron surfaces is known to us).
IRON = dict(density=7874.0, yieldStress=150e6, young=211e9, poisson=0.29)
#: Loading elements (hammer, piston, relaxation assists) are steel "with a high yield stress" so
#: that they deform only elastically (thesis 4.2; contact-law.md). 1 TPa puts the first yield of a
#: steel-steel contact at h_y ~ 3e4 R0, i.e. never: no special case in the law is needed.
LOADING_ELEMENT_YIELD_STRESS = 1e12


def _make(props, adhesion, friction, label, work_of_adhesion, mu, c2, friction_model="spring", **overrides):
    from yade.wrapper import ElastoPlasticAdhesiveMat

    if friction_model not in FRICTION_MODELS:
        raise ValueError(f"frictionModel={friction_model!r} (friction_model) must be one of {FRICTION_MODELS}")
    # overrides: the preset's properties (density, young, poisson, yieldStress), or any other attribute
    # of the material (e.g. highDensity, psiB), set on it; anything else is refused by name
    p = dict(props)
    p.update({k: v for k, v in overrides.items() if k in props})
    w = (work_of_adhesion if work_of_adhesion is not None else THESIS_WORK_OF_ADHESION) if adhesion else 0.0
    m = (mu if mu is not None else THESIS_FRICTION) if friction else 0.0
    if m < 0:
        raise ValueError(f"friction coefficient mu={m} must be >= 0")
    mat = ElastoPlasticAdhesiveMat(
        density=p["density"], young=p["young"], poisson=p["poisson"], yieldStress=p["yieldStress"],
        workOfAdhesion=w, frictionAngle=math.atan(m), c2=c2, frictionModel=friction_model, label=label)
    for k, v in overrides.items():
        if k in props:
            continue
        if not hasattr(mat, k):
            raise ValueError(f"material {label!r}: {k}={v!r} is not a property of the preset ({', '.join(props)}) "
                             "nor an attribute of ElastoPlasticAdhesiveMat")
        setattr(mat, k, v)
    return mat


def aluminium(adhesion=True, friction=True, label="aluminium", work_of_adhesion=None, mu=None, c2=THESIS_C2, friction_model="spring",
              **overrides):
    """Aluminium particles: 2700 kg/m^3, sigma_y 146 MPa, E 70 GPa, nu 0.30; w = 0.5 J/m^2, mu = 0.1.

    ``adhesion=False`` sets w = 0, ``friction=False`` sets mu = 0; ``friction_model`` is 'spring'
    or 'sliding' (FRICTION_MODELS); any property can be overridden by keyword (``density``,
    ``young``, ``poisson``, ``yieldStress``)."""
    return _make(ALUMINIUM, adhesion, friction, label, work_of_adhesion, mu, c2, friction_model, **overrides)


def steel(adhesion=True, friction=True, label="steel", work_of_adhesion=None, mu=None, c2=THESIS_C2, friction_model="spring", **overrides):
    """Steel particles: 7800 kg/m^3, sigma_y 400 MPa, E 210 GPa, nu 0.35; w = 0.5 J/m^2, mu = 0.1."""
    return _make(STEEL, adhesion, friction, label, work_of_adhesion, mu, c2, friction_model, **overrides)


def iron(adhesion=True, friction=True, label="iron", work_of_adhesion=None, mu=None, c2=THESIS_C2, friction_model="spring", **overrides):
    """Water-atomised iron particles (:data:`IRON`, where each value comes from): 7874 kg/m^3,
    sigma_y 150 MPa, E 211 GPa, nu 0.29; w = 0.5 J/m^2, mu = 0.1."""
    return _make(IRON, adhesion, friction, label, work_of_adhesion, mu, c2, friction_model, **overrides)


def loading_steel(label="loading_steel", friction=False, mu=None, friction_model="spring"):
    """Steel of the loading elements: steel's density and elasticity, a yield stress so high that
    they deform only elastically, no adhesion (w = 0 makes every pair with them non-adhesive).
    Its ``friction_model`` must be that of the particles it touches."""
    return _make(dict(STEEL, yieldStress=LOADING_ELEMENT_YIELD_STRESS), False, friction, label, None, mu, THESIS_C2, friction_model)
