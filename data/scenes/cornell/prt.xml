<scene>
    <!-- The Cornell box (tessellated, MTL colours: red and green walls) lit by the bundled
         studio environment, with two indirect bounces so that the walls bleed colour. -->
    <integrator type="prt">
        <string name="type" value="interreflection" />
        <integer name="bounce" value="2" />
        <integer name="PRTSampleCount" value="1024" />
        <string name="cubemap" value="../../env/studio.exr" />
    </integrator>
    <mesh type="obj">
        <string name="filename" value="cornell_box_tess.obj"/>
        <bsdf type="diffuse"/>
    </mesh>
</scene>
