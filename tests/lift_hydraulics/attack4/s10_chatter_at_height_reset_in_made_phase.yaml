# Single fault b2_chatter, as the shipped b2_chatter scenario, but the reset lands one scan later
# (t = 5.01, a scan in which the chattering B2 reads made). The scenario says "with the load off
# home the reset is refused". hold_lost_up needs B2 open in this scan; in a made scan the reset's
# HOLD_KEPT guard holds, and no report is made in that scan (hold_reported persists while locked).
# Expected (per the change): reset refused with the load up, in either phase.
duration: 12.0
events:
  - {t: 0.5, cmd: clamp}
  - {t: 3.0, cmd: raise}
  - {t: 4.0, fault: b2_chatter, active: true}
  - {t: 5.01, cmd: reset}
  - {t: 6.0, cmd: reset}
  - {t: 6.51, cmd: reset}
