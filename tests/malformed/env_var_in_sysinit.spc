# expect: 4:11: SYSINIT may mention only system variables, found
ENV: e;
SYS: x;
SYSINIT: !e;
