# expect: 3:11: expected ';' to end the SYSINIT section, found end of file
SYS: x;
SYSINIT: x
