# expect: 3:10: '[]' is not allowed in SYSINIT: an initial condition is a
SYS: x;
SYSINIT: [] x;
