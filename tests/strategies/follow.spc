# The system copies the environment's bit; the environment may not keep x
# two steps in a row and must raise it infinitely often.
ENV: x;
SYS: y;
ENVINIT: !x;
SYSINIT: !y;
ENVTRANS: [](x -> !x');
SYSTRANS: [](y' <-> x');
ENVGOAL: []<>x;
SYSGOAL: []<>y;
