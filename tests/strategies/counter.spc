# A counter the system moves by at most 1 per step; it must reach 0 and 4
# infinitely often (the shape of gr1c's examples/counter.spc).
ENV:;
SYS: y [0,4];
ENVINIT:;
SYSINIT: y=4;
ENVTRANS:;
SYSTRANS:
  []((y=4) -> (y'=3 | y'=4))
& []((y=3) -> (y'=2 | y'=3 | y'=4))
& []((y=2) -> (y'=1 | y'=2 | y'=3))
& []((y=1) -> (y'=0 | y'=1 | y'=2))
& []((y=0) -> (y'=0 | y'=1));
ENVGOAL:;
SYSGOAL: []<>y=0 & []<>y=4;
