# expect: 3:12: unexpected character '@' in the SYSINIT section
SYS: x;
SYSINIT: x @ x;
