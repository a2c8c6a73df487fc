# expect: 3:12: expected a comparison such as '= 3', an operator or ';' to
SYS: x y;
SYSINIT: x y;
