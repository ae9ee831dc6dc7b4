"""One preset per case of the paper (Goman, Khramtsovsky & Kolesnikov 2008), named after its figure.

Flight condition M 0.4, H 5 km (ISA) unless said; x_cg as in the paper (F-18 0.25 cbar,
F-16 0.35 cbar).  Ranges are chosen to show each figure's whole attainable region inside
the aircraft's data validity; resolution 40 x 40 as in the paper, lines 121 points.
"""
from __future__ import annotations

from dataclasses import dataclass

from .compute import AxisSpec, SectionSpec
from .errors import SpecError
from .units import DEG

RED = ("alpha", "beta", "omega_v")
N = 40
NL = 121


@dataclass(frozen=True)
class Preset:
    name: str
    figure: str
    description: str
    spec: SectionSpec

    @property
    def kind(self) -> str:
        return "line" if len(self.spec.axes) == 1 else "section"


def _ax(name, lo, hi, n=N):
    scale = 1.0 if name in ("mach", "altitude", "radius", "V") else DEG
    return AxisSpec(name, lo * scale, hi * scale, n)


def _red(ac, axes, fixed, title, x_cg=None):
    return SectionSpec(aircraft=ac, system="reduced", constraints=RED, axes=tuple(axes),
                       fixed=tuple(sorted((k, v * DEG) for k, v in fixed.items())), altitude=5000.0,
                       mach=0.4, x_cg=x_cg, title=title)


def _four(ac, fig, alpha_rng, beta_rng, wv_rng, alpha_c, alpha_d, label, x_cg):
    a, b, c, d = (f"{fig}{s}" for s in "abcd")
    return [
        Preset(f"{ac.split('-')[0]}-fig{a}", f"Fig. {a}", f"{label}: alpha x beta at Omega_V = 0",
               _red(ac, [_ax("alpha", *alpha_rng), _ax("beta", *beta_rng)], {"omega_v": 0.0},
                    f"{label}, Fig. {a}: alpha x beta, Omega_V = 0, M 0.4, H 5 km", x_cg)),
        Preset(f"{ac.split('-')[0]}-fig{b}", f"Fig. {b}", f"{label}: alpha x Omega_V at beta = 0",
               _red(ac, [_ax("alpha", *alpha_rng), _ax("omega_v", *wv_rng)], {"beta": 0.0},
                    f"{label}, Fig. {b}: alpha x Omega_V, beta = 0, M 0.4, H 5 km", x_cg)),
        Preset(f"{ac.split('-')[0]}-fig{c}", f"Fig. {c}", f"{label}: Omega_V x beta at alpha = {alpha_c} deg",
               _red(ac, [_ax("omega_v", *wv_rng), _ax("beta", *beta_rng)], {"alpha": alpha_c},
                    f"{label}, Fig. {c}: Omega_V x beta, alpha = {alpha_c} deg, M 0.4, H 5 km", x_cg)),
        Preset(f"{ac.split('-')[0]}-fig{d}", f"Fig. {d}", f"{label}: Omega_V x beta at alpha = {alpha_d} deg",
               _red(ac, [_ax("omega_v", *wv_rng), _ax("beta", *beta_rng)], {"alpha": alpha_d},
                    f"{label}, Fig. {d}: Omega_V x beta, alpha = {alpha_d} deg, M 0.4, H 5 km", x_cg)),
    ]


def _build() -> dict[str, Preset]:
    p: list[Preset] = []
    full_turn = ("V", "radius", "gamma", "beta")
    for fig, sign, side in (("3a", 1.0, "right"), ("3b", -1.0, "left")):
        p.append(Preset(f"f18-fig{fig}", f"Fig. {fig}", f"F-18 HARV: Mach x altitude envelope of level {side} turns, R = 800 m",
                        SectionSpec(aircraft="f18-harv", system="full", constraints=full_turn,
                                    axes=(_ax("mach", 0.1, 0.6), _ax("altitude", 0.0, 15000.0)),
                                    fixed=(("beta", 0.0), ("gamma", 0.0), ("radius", sign * 800.0)),
                                    altitude=5000.0, mach=0.4, x_cg=0.25,
                                    title=f"F-18 HARV, Fig. {fig}: level {side} turns R = 800 m, beta = 0")))
    p.append(Preset("f18-fig3d", "Fig. 3d", "F-18 HARV: gamma x Omega of all steady helices, M 0.4, H 5 km",
                    SectionSpec(aircraft="f18-harv", system="full", constraints=("V", "turn_rate", "gamma", "beta"),
                                axes=(_ax("turn_rate", -15.0, 15.0), _ax("gamma", -90.0, 40.0)),
                                fixed=(("beta", 0.0),), altitude=5000.0, mach=0.4, x_cg=0.25,
                                title="F-18 HARV, Fig. 3d: steady helices gamma x Omega, M 0.4, H 5 km")))
    p += _four("f18-harv", "4", (-10.0, 80.0), (-20.0, 20.0), (-200.0, 200.0), 10.0, 20.0, "F-18 HARV", 0.25)
    p.append(Preset("f18-fig5", "Fig. 5", "F-18 HARV: line alpha = 10 deg, beta = 0, Omega_V 0..145 deg/s",
                    _red("f18-harv", [_ax("omega_v", 0.0, 145.0, NL)], {"alpha": 10.0, "beta": 0.0},
                         "F-18 HARV, Fig. 5: alpha = 10 deg, beta = 0, Omega_V 0..145 deg/s", 0.25)))
    p += _four("f16", "6", (-20.0, 90.0), (-30.0, 30.0), (-400.0, 400.0), 10.0, 35.0, "F-16", 0.35)
    p.append(Preset("f16-fig7", "Fig. 7", "F-16: line alpha = 10 deg, beta = 0, Omega_V 0..360 deg/s",
                    _red("f16", [_ax("omega_v", 0.0, 360.0, NL)], {"alpha": 10.0, "beta": 0.0},
                         "F-16, Fig. 7: alpha = 10 deg, beta = 0, Omega_V 0..360 deg/s", 0.35)))
    p += _four("f14", "8", (-5.0, 55.0), (-20.0, 20.0), (-120.0, 120.0), 10.0, 20.0, "F-14 (substitute data)", None)
    p.append(Preset("f14-fig9", "Fig. 9", "F-14: line beta = 0, Omega_V = 0, alpha 0..40 deg",
                    _red("f14", [_ax("alpha", 0.0, 40.0, NL)], {"beta": 0.0, "omega_v": 0.0},
                         "F-14 (substitute data), Fig. 9: beta = 0, Omega_V = 0, alpha 0..40 deg", None)))
    p += _jsbsim()
    return {x.name: x for x in p}


def _jsbsim() -> list[Preset]:
    """JSBSim models (JSBSim's standard atmosphere, JSBSim's loaded cg): the f16 beside the
    paper's Fig. 6a/6b (M 0.4, H 5 km), the f15 (its tables start at M 0.5: M 0.7) and the 737's
    climb and descent envelope."""
    def red(ac, axes, fixed, title, mach=0.4):
        return SectionSpec(aircraft=ac, system="reduced", constraints=RED, axes=tuple(axes),
                           fixed=tuple(sorted((k, v * DEG) for k, v in fixed.items())), altitude=5000.0,
                           mach=mach, atmosphere="jsbsim", title=title)

    return [
        Preset("jsbsim-f16-ab", "cf. Fig. 6a", "JSBSim f16: alpha x beta at Omega_V = 0 (compare f16-fig6a)",
               red("jsbsim:f16", [_ax("alpha", -10.0, 44.9), _ax("beta", -20.0, 20.0)], {"omega_v": 0.0},
                   "JSBSim f16: alpha x beta, Omega_V = 0, M 0.4, H 5 km")),
        Preset("jsbsim-f16-aw", "cf. Fig. 6b", "JSBSim f16: alpha x Omega_V at beta = 0 (compare f16-fig6b)",
               red("jsbsim:f16", [_ax("alpha", -10.0, 44.9), _ax("omega_v", -400.0, 400.0)], {"beta": 0.0},
                   "JSBSim f16: alpha x Omega_V, beta = 0, M 0.4, H 5 km")),
        Preset("jsbsim-f15-ab", "", "JSBSim f15: alpha x beta at Omega_V = 0, M 0.7",
               red("jsbsim:f15", [_ax("alpha", 0.1, 19.9), _ax("beta", -20.0, 20.0)], {"omega_v": 0.0},
                   "JSBSim f15: alpha x beta, Omega_V = 0, M 0.7, H 5 km", mach=0.7)),
        Preset("jsbsim-737-vg", "", "JSBSim 737: V x gamma of steady climbs and descents, H 5 km",
               SectionSpec(aircraft="jsbsim:737", system="full", constraints=("V", "turn_rate", "gamma", "beta"),
                           axes=(_ax("V", 110.0, 260.0), _ax("gamma", -12.0, 12.0)),
                           fixed=(("beta", 0.0), ("turn_rate", 0.0)), altitude=5000.0, mach=0.5,
                           atmosphere="jsbsim", title="JSBSim 737: V x gamma, level wings, H 5 km")),
    ] + _c172p()


def _c172p() -> list[Preset]:
    """The JSBSim c172p at 5,000 ft: its V x gamma envelope (the climb the engine gives, the stall
    at the low-speed edge) and its alpha x beta section at 100 kt (reduced system: the propeller
    at throttle 0, windmilling, feeds the slipstream the aerodynamics read)."""
    from .jsbsim.atmosphere import air_english

    kt, h = 0.514444, 5000.0 * 0.3048
    mach_100 = 100 * kt / (air_english(5000.0)["a"] * 0.3048)
    return [
        Preset("jsbsim-c172p-vg", "", "JSBSim c172p: V x gamma of steady climbs and descents, 5,000 ft",
               SectionSpec(aircraft="jsbsim:c172p", system="full", constraints=("V", "turn_rate", "gamma", "beta"),
                           axes=(AxisSpec("V", 40 * kt, 140 * kt, N), _ax("gamma", -10.0, 10.0)),
                           fixed=(("beta", 0.0), ("turn_rate", 0.0)), altitude=h, mach=mach_100,
                           atmosphere="jsbsim", title="JSBSim c172p: V x gamma, level wings, 5,000 ft")),
        Preset("jsbsim-c172p-vg-flaps20", "", "JSBSim c172p, flaps 20 deg: V x gamma, 5,000 ft (a configuration "
               "parameter: compare jsbsim-c172p-vg)",
               SectionSpec(aircraft="jsbsim:c172p", system="full", constraints=("V", "turn_rate", "gamma", "beta"),
                           axes=(AxisSpec("V", 40 * kt, 140 * kt, N), _ax("gamma", -10.0, 10.0)),
                           fixed=(("beta", 0.0), ("flaps", 20 * DEG), ("turn_rate", 0.0)), altitude=h, mach=mach_100,
                           atmosphere="jsbsim", title="JSBSim c172p, flaps 20 deg: V x gamma, level wings, 5,000 ft")),
        Preset("jsbsim-c172p-ab", "", "JSBSim c172p: alpha x beta at Omega_V = 0, 100 kt, 5,000 ft",
               SectionSpec(aircraft="jsbsim:c172p", system="reduced", constraints=RED,
                           axes=(_ax("alpha", -4.9, 19.9), _ax("beta", -19.9, 19.9)), fixed=(("omega_v", 0.0),),
                           altitude=h, mach=mach_100, atmosphere="jsbsim",
                           title="JSBSim c172p: alpha x beta, Omega_V = 0, 100 kt, 5,000 ft")),
    ]


PRESETS = _build()


@dataclass(frozen=True)
class AtlasPreset:
    name: str
    description: str
    atlas: "AtlasSpec"  # noqa: F821  (engine.atlas imports this module's neighbours, not the reverse)
    kind: str = "atlas"


def _build_atlases() -> dict[str, AtlasPreset]:
    from .atlas import AtlasSpec, Sweep

    base = PRESETS["f16-fig6a"].spec
    env = AtlasSpec(base, (Sweep("mach", (0.2, 0.3, 0.4, 0.5, 0.6)), Sweep("altitude", (0.0, 5000.0, 10000.0))),
                    title="F-16, Fig. 6a over the envelope: alpha x beta, Omega_V = 0")
    return {"f16-envelope": AtlasPreset("f16-envelope", "F-16: alpha x beta (Fig. 6a) over Mach 0.2-0.6 x "
                                        "altitude 0, 5, 10 km", env)}


ATLAS_PRESETS = _build_atlases()


def get_preset(name: str) -> Preset:
    if name not in PRESETS:
        raise SpecError(f"unknown preset {name!r}; known: {', '.join(PRESETS)}")
    return PRESETS[name]
