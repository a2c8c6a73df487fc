# expect: 6:1: under --init ONE_SIDE_INIT at most one of ENVINIT and
# args: --init ONE_SIDE_INIT
ENV: e;
SYS: x;
ENVINIT: e;
SYSINIT: x;
