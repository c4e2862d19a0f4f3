"""Published values the benchmarks compare against (one place, so the tables that quote them agree).

ADODG case 1 (NACA 0012, Mach 0.85, alpha 0, inviscid): SU2's Euler Cd on its medium grid; other codes in
the ADODG comparisons give about 0.047.
"""

SU2_MEDIUM_CD = 0.0469
