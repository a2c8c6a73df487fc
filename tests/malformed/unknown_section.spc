# expect: 3:1: expected a section header such as 'SYS:', found 'OUTPUTS'
SYS: x;
OUTPUTS: x;
