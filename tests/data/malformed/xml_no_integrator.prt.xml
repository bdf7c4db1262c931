<scene><integrator type="path"/><mesh type="obj"><string name="filename" value="m.obj"/></mesh></scene>
