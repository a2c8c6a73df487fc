# expect: 3:20: expected a formula, found ';'
SYS: x;
SYSTRANS: [] x & [];
