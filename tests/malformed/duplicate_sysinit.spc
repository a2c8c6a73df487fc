# expect: 4:1: second SYSINIT section (SYSINIT may appear only once; the
SYS: x;
SYSINIT: x;
SYSINIT:;
