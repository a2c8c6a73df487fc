# expect: 3:15: expected ';' to end the SYSINIT section, found ')' with no
SYS: x;
SYSINIT: x & x);
