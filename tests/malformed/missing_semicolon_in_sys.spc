# expect: 2:9: expected ';' to end the SYS section, found 'SYSINIT:'
SYS: x y
SYSINIT: x;
