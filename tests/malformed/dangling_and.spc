# expect: 3:13: expected a formula, found ';'
SYS: x;
SYSINIT: x &;
