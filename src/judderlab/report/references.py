"""The literature behind the laws and criteria the report uses (numbers as in the thesis).

Keys are used by the sections to say which reference a statement rests on.
"""

from __future__ import annotations

__all__ = ["REFERENCES", "USED_FOR"]

REFERENCES = {
    "gregori2010": ("I. R. S. Gregori, \u201cEstudo da influ\u00eancia do material de atrito dos discos de "
                    "embreagem sobre o fen\u00f4meno de trepida\u00e7\u00e3o (judder) em ve\u00edculos\u201d, MSc "
                    "thesis, Centro Universit\u00e1rio da FEI, S\u00e3o Bernardo do Campo, 2010 (ZF Sachs Brazil)."),
    "nbr14375": ("ABNT NBR 14375: Crit\u00e9rio de pontua\u00e7\u00e3o para avalia\u00e7\u00e3o subjetiva "
                 "veicular, March 1997 (thesis ref. [26]); the ZF Sachs judder rating, thesis Table 2."),
    "maucher1990": ("P. Maucher, \u201cClutch chatter\u201d, Proceedings of the 4th International Symposium "
                    "on Torsional Vibrations in the Drive Train, Baden-Baden, 1990, pp. 109-124 (thesis ref. [16])."),
    "albers1998": ("A. Albers, D. Herbst, \u201cChatter \u2013 causes and solutions\u201d, Proceedings of the "
                   "6th LuK Symposium, 1998, pp. 23-45 (thesis ref. [17])."),
    "canudas1995": ("C. Canudas de Wit, H. Olsson, K. J. \u00c5str\u00f6m, P. Lischinsky, \u201cA new model for "
                    "control of systems with friction\u201d, IEEE Transactions on Automatic Control 40(3), "
                    "1995, pp. 419-425 (thesis ref. [15])."),
    "cjme2023": ("Chinese Journal of Mechanical Engineering (CJME), 2023: the friction-gradient judder criterion "
                 "d\u03bc/dv < \u22120.005 s/m used by judderlab identify (the article's authors and pages are not "
                 "recorded in this project; not a thesis reference)."),
}

# what each reference is used for in the report
USED_FOR = {
    "gregori2010": "virtual judder bench and R factor R = -(C_coupled - C_free) (Eq. 5.8), the 0.10 N*m*s/rad "
                   "verdict (§5.2), the shipped materials F6/F8/F9 (ch. 6), the vehicle model (§5.5), the "
                   "wear-dynamometer identification (§6); Fig. 31 (thermal limits of a vehicle clutch), "
                   "Fig. 51 (bar angle of one bench test, coupled then free), Figs. 54-62 (measured μ(v) of F6, "
                   "F8, F9 per "
                   "temperature), Figs. 63/71 (R per material and temperature), Figs. 74-76 (simulated C180 "
                   "launches: speeds and acceleration)",
    "nbr14375": "subjective judder rating of launch accelerations (Table 2 notes 1-4.5, index 10-1, "
                "acceptable / borderline / not acceptable)",
    "maucher1990": "simplified driveline model: damping versus friction gradient mu', R_lin = -i F_n r_m^2 dmu/dv",
    "albers1998": "judder mechanisms and the 0.05-0.10 N*m*s/rad damping range of vehicle drivelines "
                  "(the 'marginal' band)",
    "cjme2023": "the identification flag cjme_critical (fitted gradient below -0.005 s/m) and cjme_certain "
                "(its whole 95 % interval below it)",
    "canudas1995": "stick-slip and friction models (LuGre), the friction dynamics behind self-excited judder",
}
