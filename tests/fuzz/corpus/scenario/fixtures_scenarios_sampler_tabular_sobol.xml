<?xml version="1.0" encoding="UTF-8"?>
<scenario format="1" name="tabular-sobol">
  <sampling samples="100000" seed="99" sequence="sobol"/>
  <param name="user.level"><tabular values="10 20 30 40 50 60" weights="1 0 2 3 4 0"/></param>
</scenario>
